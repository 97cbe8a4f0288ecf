// The fiducials a stream publishes: the skin markers of the scan from a
// --fiducials file, checked against the mesh, or else the mesh's landmarks.
#pragma once

#include <string>
#include <vector>

#include "lungstream/mesh/mesh.h"
#include "lungstream/proto/proto.h"
#include "lungstream/result.h"

namespace lungstream::server {

// A fiducial farther than this from the mesh's bounding box is not a marker
// on this patient (another scan, or another unit).
inline constexpr double kMaxFiducialDistanceMm = 300.0;

// `csv` empty: the mesh's landmarks (mesh::lung_landmarks) and its centroid.
// Otherwise the file (clients/sdk, read_fiducials_csv: name,x_mm,y_mm,z_mm in
// the mesh's frame). Errors: io when it cannot be read; invalid_argument for
// a malformed file (the line named), fewer than 3 fiducials, or one farther
// than kMaxFiducialDistanceMm from the mesh.
Result<std::vector<v1::Fiducial>> model_fiducials(const std::string& csv, const mesh::Mesh& mesh);

}  // namespace lungstream::server
