#pragma once

#include <opencv2/core.hpp>

#include <string>

namespace calib {

// Reads an image file whole, or says why not: never an image decoded from
// part of a file. Checks, in order, each failure a message in *error that
// says what is wrong without the path (the caller puts the path first, with
// its own context: "left01.jpg: cannot read the image: <what>"):
// - the path exists ("broken symbolic link to 'target'" for a dangling
//   link; strerror otherwise), is a regular file and is not empty;
// - a JPEG (FF D8 FF) has its end-of-image marker (FF D9) after its last
//   start-of-scan (FF DA): "truncated JPEG: no end-of-image marker after the
//   image data (12345 bytes)" (libjpeg would decode such a file partly, fill
//   the rest grey and print "Premature end of JPEG file" naming no file);
// - a PNG's chunks run, each within the file, up to IEND: "truncated PNG:
//   chunk 'IDAT' at byte 57 needs 8192 bytes, the file ends at 4000";
// - cv::imdecode gives an image: "cannot be decoded as an image (a PNG,
//   JPEG, BMP, TIFF or PNM file)".
// `imread_flags` are cv::imread's (cv::IMREAD_GRAYSCALE, ...). The file is
// noted as an input of the run (input_files.h). Thread-safe.
bool ReadImageFile(const std::string& path,
                   int imread_flags,
                   cv::Mat* image,
                   std::string* error);

// The checks of ReadImageFile on bytes already read ("" when complete, else
// the <what> of its message); for the fuzz harness and tests.
std::string ImageBytesIncomplete(const std::string& bytes);

}  // namespace calib
