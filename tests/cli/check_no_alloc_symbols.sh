#!/usr/bin/env bash
# Link check of the loop path: the object files of the translation units called per control step must not
# reference the heap or exceptions. Lists each object's undefined symbols (`nm -C --undefined-only`) and fails
# on any of: malloc, calloc, realloc, operator new (every overload, new[] included), __cxa_allocate_exception,
# __cxa_throw. A reference anywhere in the object counts, so a helper that allocates in the same TU as the step
# fails the check even when the step itself does not call it: keep start-up code out of these TUs.
#
# Usage: check_no_alloc_symbols.sh NM EXPECTED_COUNT OBJECT...
#   NM              the nm of the target (CMAKE_NM: aarch64-linux-gnu-nm in cross builds)
#   EXPECTED_COUNT  how many objects the caller meant to pass (guards against an empty generator-expression
#                   list silently passing)
# Exit 0: clean; 1: a forbidden reference (each printed as object: symbol); 2: usage error.
set -uo pipefail
if (($# < 3)); then
  echo "usage: $0 NM EXPECTED_COUNT OBJECT..." >&2
  exit 2
fi
nm_tool=$1
expected=$2
shift 2
if (($# != expected)); then
  echo "check_no_alloc_symbols: expected $expected object files, got $#: $*" >&2
  exit 2
fi
# C symbols match as whole words (not e.g. "malloc_trim_guard"); C++ ones as demangled prefixes.
forbidden='^(malloc|calloc|realloc|__cxa_allocate_exception|__cxa_throw)(@.*)?$|^operator new'
bad=0
for obj in "$@"; do
  if [[ ! -f $obj ]]; then
    echo "check_no_alloc_symbols: missing object file $obj" >&2
    exit 2
  fi
  if ! syms=$("$nm_tool" -C --undefined-only "$obj" 2>&1); then
    echo "check_no_alloc_symbols: $nm_tool failed on $obj: $syms" >&2
    exit 2
  fi
  # nm prints "                 U name"; keep the name.
  while IFS= read -r name; do
    if [[ $name =~ $forbidden ]]; then
      echo "FORBIDDEN ${obj##*/CMakeFiles/}: $name"
      bad=1
    fi
  done < <(sed -E 's/^[[:space:]]*[Uw][[:space:]]+//' <<<"$syms")
done
if ((bad)); then
  echo "check_no_alloc_symbols: the loop path references the heap or throws (see FORBIDDEN lines)"
  exit 1
fi
echo "check_no_alloc_symbols: $# loop-path objects, no malloc/calloc/realloc/operator new/__cxa_throw references"
