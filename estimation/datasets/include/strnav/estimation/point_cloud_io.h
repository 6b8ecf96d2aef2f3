// 3D point clouds as plain structs, and their readers: PLY through PCL's io; by hand
// where PCL has no reader (ASCII VTK legacy polydata, libpointmatcher's CSV, KITTI's
// velodyne .bin) or its reader trusts the file (PCD: PCL's PCDReader crashed on
// malformed headers and ASCII data). No PCL type appears in this header; only
// estimation/datasets/src/pcd_io.cc includes PCL.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace strnav::estimation {

/// A 3D point cloud: points (m, in the cloud's frame) and, when the file has one, an
/// intensity per point (empty otherwise).
struct PointCloud3 {
  std::vector<Eigen::Vector3d> points;
  std::vector<float> intensity;  ///< empty, or one value per point
  size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
};

/// Reads a PCD file (v0.5-0.7; DATA ascii, binary or binary_compressed) with fields x, y,
/// z (F, 4 or 8 bytes) and optionally intensity (any TYPE, as float); other fields are
/// skipped. Points are kept as stored, NaN ones included (an organized cloud marks
/// missing returns with NaN; see RemoveNonFinitePoints). Throws std::runtime_error naming
/// the file and, for a bad header or ASCII line, the line: an unknown or repeated
/// keyword, a control byte, FIELDS without x/y/z, SIZE/TYPE/COUNT that disagree with
/// FIELDS, POINTS != WIDTH * HEIGHT, more points than the file can hold, an unknown DATA
/// encoding; ASCII lines with a value that is not a finite number or "nan", too few or
/// too many values or lines; binary data shorter than the points; a compressed block cut
/// short, corrupt, or claiming more than LZF can unpack. Files above kMaxCloudFileBytes
/// and ones that are not regular files are refused.
PointCloud3 ReadPcd(const std::string& path);

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// Writes x y z (float) and, when the cloud has intensity, intensity, with PCL's writer.
/// Written atomically (temporary name, then rename). Throws std::runtime_error naming the
/// file when it cannot be written, std::invalid_argument when intensity does not match.
void WritePcd(const std::string& path, const PointCloud3& cloud,
              PcdEncoding encoding = PcdEncoding::kBinary);

/// Reads an ASCII VTK legacy file (`# vtk DataFile Version x.y`, title, ASCII, DATASET
/// POLYDATA or UNSTRUCTURED_GRID, POINTS n float|double, then 3 n coordinates in free
/// layout). Sections after the points (VERTICES, POINT_DATA, ...) are ignored. Throws
/// std::runtime_error "path:line: what" for a missing or wrong header line, a BINARY
/// file, a POINTS line without a count or type, a coordinate that is not a number, or
/// fewer coordinates than announced.
PointCloud3 ReadVtkPoints(const std::string& path);

/// Reads a PLY file (ascii or binary, through PCL's PLYReader): the vertices' x, y, z and,
/// if present, intensity. Throws std::runtime_error naming the file.
PointCloud3 ReadPly(const std::string& path);

/// The largest PCD, VTK, CSV or .bin cloud file read (2 GiB; a bzip2-compressed VTK or CSV
/// file: what it decompresses to).
inline constexpr unsigned long long kMaxCloudFileBytes = 2ULL << 30;

/// Reads libpointmatcher's CSV: comma-separated columns, an optional header line naming
/// them (x, y and optionally z, intensity; other columns ignored); without a header the
/// columns are x, y[, z] (2D points get z = 0). Throws std::runtime_error "path:line:
/// what" for a column that is not a finite number or is missing, a header without x and
/// y, or no point.
PointCloud3 ReadCsvPoints(const std::string& path);

/// Reads a KITTI velodyne scan: float32 x, y, z, reflectance per point (the reflectance
/// as intensity). Throws std::runtime_error naming the file when its size is not a
/// whole number of 16-byte points.
PointCloud3 ReadKittiBin(const std::string& path);

/// By extension: ReadPcd (.pcd), ReadPly (.ply), ReadVtkPoints (.vtk), ReadCsvPoints
/// (.csv), ReadKittiBin (.bin); std::runtime_error naming the path for any other.
PointCloud3 ReadPointCloud(const std::string& path);

/// The cloud without its non-finite points (intensity kept in step); returns how many were
/// removed through `removed` when not null.
PointCloud3 RemoveNonFinitePoints(const PointCloud3& cloud, size_t* removed = nullptr);

}  // namespace strnav::estimation
