#pragma once

#include "evaluate/batch.h"

#include <string>

namespace idvo::cli {

// Reads a batch manifest (evaluate/batch.h): `.toml` files as TOML (the same keys, methods as
// [[methods]] tables), anything else as JSON. Errors name the file and, for syntax, the line.
evaluate::Manifest ReadManifestFile(const std::string& path);

}  // namespace idvo::cli
