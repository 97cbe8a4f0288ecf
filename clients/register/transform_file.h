// A model-to-world transform read back from the JSON `lungstream-register
// fiducials --json` writes (rotation: three rows, translation_mm, scale), for
// `surface --init` and lungstream-view's --registration.
#pragma once

#include <string>

#include "lungstream/result.h"
#include "lungstream/sdk/registration.h"

namespace lungstream::register_cli {

// Errors: io when the file cannot be read; parse for missing keys, wrong
// shapes, non-finite numbers, a rotation that is not proper, a scale that is
// not positive (one line naming the file). Safe on untrusted files.
Result<sdk::RigidTransform> read_transform_json(const std::string& path);

}  // namespace lungstream::register_cli
