#pragma once

#include "core/geometry/point_cloud.h"
#include "core/geometry/rigid3.h"

#include <string>
#include <string_view>

namespace calib {

// Readers and writers of point clouds (docs/formats.md, "Point clouds").
//
//   PLY  "ply" header, `format ascii 1.0` or `format binary_little_endian 1.0`;
//        the `vertex` element's properties x, y, z (required) and nx, ny, nz
//        (optional, all three or none) are read, any other property and any
//        other element (faces, ...) are skipped; property types char/uchar/
//        short/ushort/int/uint/float/double and their int8...float64 aliases;
//        list properties are skipped in other elements, an error in `vertex`.
//        comment / obj_info lines are ignored. binary_big_endian is refused.
//   XYZ  one point per line, `x y z` or `x y z nx ny nz`, under the numeric
//        line rules of calibration.txt (core/io/text_parsing.h: spaces, tabs or
//        commas, brackets ignored, '#' comments, blank lines, a first line of
//        words is a header); every line the same number of fields.
//   CSV  the same rules (commas are separators there too), with an optional
//        header naming the columns: when the header has x, y, z (and nx, ny,
//        nz) columns, those are read in any order among other columns;
//        without a header the first 3 (or 6) columns are x y z (nx ny nz).
//
// Numbers must be finite (a NaN vertex is an error, not skipped: it would
// vanish silently); normals must have a norm within [0.5, 2] or be exactly
// (0, 0, 0) on every point (then the cloud is read without normals) and are
// stored normalised. Content larger than 1 GiB is refused.
// Errors are one line and name where: "<path>:<line>: <what>" for text (PLY
// header or ASCII body lines are counted from 1), "<path>: byte <offset>:
// <what>" for the binary body (offset from the start of the file), "<path>:
// <what>" for the file as a whole. Nothing here throws.

enum class PointCloudFormat { kAuto, kPly, kXyz, kCsv };

// "ply", "xyz", "csv" -> the format; false otherwise.
bool ParsePointCloudFormat(std::string_view name, PointCloudFormat* format);

// The format of `path` by extension (.ply; .xyz, .txt, .pts; .csv), else by
// content: "ply" magic -> PLY, a comma on the first data line -> CSV, else XYZ.
PointCloudFormat GuessPointCloudFormat(const std::string& path,
                                       std::string_view content);

// Parses `content` (kAuto: GuessPointCloudFormat). `path` is used only in
// messages and copied into cloud->path. An empty cloud (no vertex) is an error:
// "<path>: no points". *cloud is only written on success, *error only on
// failure; neither may be null.
bool ParsePointCloud(std::string_view content,
                     const std::string& path,
                     PointCloudFormat format,
                     PointCloud* cloud,
                     std::string* error);

// Reads the file and parses it (ReadTextFile's "<path>: <reason>" when it
// cannot be read).
bool ReadPointCloud(const std::string& path,
                    PointCloudFormat format,
                    PointCloud* cloud,
                    std::string* error);

// The cloud as PLY, with normals when it has them; ASCII numbers are the
// shortest text that reads back as the same double (FormatDouble), binary
// values are little-endian doubles, so both round-trip exactly. A comment line
// `comment <comment>` is written when `comment` is not empty (newlines in it
// become spaces).
std::string PointCloudToPly(const PointCloud& cloud,
                            bool binary,
                            const std::string& comment = "");

// The cloud as XYZ text: "x y z\n" or "x y z nx ny nz\n" per point (shortest
// round-trip numbers), no header.
std::string PointCloudToXyz(const PointCloud& cloud);

// A rigid transform given as text (calib_register --init): either 16 numbers, a
// 4x4 matrix row by row (the bottom row [0 0 0 1]; the rotation block projected
// onto SO(3) as Rigid3FromMatrix4 does, within 1e-4), or 7 numbers
// "x, y, z, qx, qy, qz, qw" (translation in metres, the quaternion normalised,
// its norm within [0.9, 1.1]). Numbers are separated as in XYZ files (spaces,
// tabs, commas, newlines, brackets; '#' comments). `what` names the source in
// messages ("--init" or a path): "--init: expected 16 numbers (a 4x4 matrix) or
// 7 (x,y,z,qx,qy,qz,qw), found 5", "--init: value 3 'abc' is not a number",
// "--init: the 3x3 block is not a rotation (det -1.0)". *transform is only
// written on success.
bool ParseRigidTransformText(std::string_view text,
                             const std::string& what,
                             Rigid3* transform,
                             std::string* error);

}  // namespace calib
