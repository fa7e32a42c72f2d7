# Real-kernel tests: boots Debian's kernel under qemu with a busybox initramfs (run_vm.sh) and runs them on a real
# SocketCAN stack (vcan0). ctest runs it as `vm.socketcan` (label vm).
#
# Adding to the VM run (no edit of this file needed):
#   - tests/vm/<name>_vmtest.cpp  → a statically linked executable <name>_vmtest in the VM's /bin
#                                   (linked with rov_drivers, rov_platform, rov_host_sim);
#   - tests/vm/cases/NN_<what>.sh → a case script run in name order by busybox sh (pass = exit 0); other files in
#                                   cases/ (expected outputs) sit next to it in /cases;
#   - tests/vm/modules.txt        → kernel modules (name [params]) loaded with insmod before the cases.
# Targets built elsewhere can join with set_property(GLOBAL APPEND PROPERTY ROV_VM_TARGETS <target>), data files
# with set_property(GLOBAL APPEND PROPERTY ROV_VM_FILES "<absolute source>=<path in the VM>").
# Sanitizer builds: ASan cannot link statically, and the VM case scripts are not about memory errors. Not in a
# ROV_TEST_SET=rest folder either (tests/CMakeLists.txt).
if(CMAKE_CROSSCOMPILING OR ROV_SANITIZE OR NOT ROV_TESTS_OPTIMISED)
  return()
endif()

file(GLOB vm_srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_vmtest.cpp")
set(vm_targets)
foreach(src IN LISTS vm_srcs)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE rov_test_support rov_drivers rov_platform rov_host_sim)
  target_link_options(${name} PRIVATE -static)  # the initramfs has no C++ runtime
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/tests/vm")
  list(APPEND vm_targets ${name})
endforeach()
get_property(extra GLOBAL PROPERTY ROV_VM_TARGETS)
list(APPEND vm_targets ${extra})
if(TARGET rov-can)
  list(APPEND vm_targets rov-can)  # the bench tool (copied with its shared libraries when not static)
endif()

if(TARGET rov-sim)
  # Host-in-the-loop over vcan0 (cases/40_hil_can.sh): rov-sim and the files its scenario names.
  list(APPEND vm_targets rov-sim)
  foreach(f IN ITEMS firmware/config/bluerov2_heavy.toml firmware/config/lqi_default.toml
                      firmware/config/lqi_default_gains.toml)
    set_property(GLOBAL APPEND PROPERTY ROV_VM_FILES "${CMAKE_SOURCE_DIR}/${f}=${f}")
  endforeach()
endif()

set(vm_bin_args)
foreach(t IN LISTS vm_targets)
  list(APPEND vm_bin_args --bin "$<TARGET_FILE:${t}>")
endforeach()
get_property(vm_files GLOBAL PROPERTY ROV_VM_FILES)
foreach(f IN LISTS vm_files)
  list(APPEND vm_bin_args --file "${f}")
endforeach()

add_test(NAME vm.socketcan
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/run_vm.sh" --work "${CMAKE_BINARY_DIR}/vm"
                 --cases "${CMAKE_CURRENT_SOURCE_DIR}/cases" --modules "${CMAKE_CURRENT_SOURCE_DIR}/modules.txt"
                 --timeout 150 ${vm_bin_args})
# 77: qemu not installed (run_vm.sh says so). The kernel download is cached under build/<preset>/vm.
# COST: started first (a fresh build folder has no cost data): the VM's boot and run (33 s) is the longest test of
# the optimised set, and started after the others it was the phase's last 30 s, one core idle.
set_tests_properties(vm.socketcan PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 210 LABELS vm COST 10000)
