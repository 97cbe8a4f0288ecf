// Transforms as JSON: what the fiducials command writes (transform_file.cpp reads it back).
#include "commands.h"

namespace lungstream::register_cli {

int report(const sdk::Error& error) {
  return program::report(error.code == sdk::ErrorCode::io ? io_error(error.message)
                                                          : parse_error(error.message));
}

nlohmann::json transform_json(const sdk::RigidTransform& t) {
  return {{"rotation", t.rotation}, {"translation_mm", t.translation_mm}, {"scale", t.scale}};
}

}  // namespace lungstream::register_cli
