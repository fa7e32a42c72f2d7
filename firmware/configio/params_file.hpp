#pragma once
/// The parameters file (docs/pilot.md, "Parameters"): what a ground station changed over MAVLink, kept on the
/// vehicle across restarts. One "NAME VALUE" per line (MAVProxy's `param save` format; '#' starts a comment),
/// only the values that differ from the configuration files' (ParamStore::base), written atomically.
#include <string>

#include "firmware/link/params.hpp"

namespace firmware::config {

/// Reads `path` into the store over its base values. A missing file is no error (nothing changed yet); a
/// line that is not "NAME VALUE", an unknown name, a value the table refuses or a name given twice is a
/// ConfigError "<path>:<line>: NAME = VALUE: <why>". Returns how many values it set.
int load_params_file(const std::string& path, link::ParamStore& store);

/// Writes every value that differs from its base to `path` (temporary file in the same folder, fsync,
/// rename, fsync of the folder): a power cut leaves the old file or the new one. False with a reason.
[[nodiscard]] bool save_params_file(const std::string& path, const link::ParamStore& store, std::string& why);

}  // namespace firmware::config
