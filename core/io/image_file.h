#pragma once

#include <opencv2/core.hpp>

#include <functional>
#include <mutex>
#include <string>
#include <vector>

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
//   JPEG, BMP, TIFF or PNM file)";
// - the decoders (libjpeg, libpng, OpenCV's own log) said nothing that means
//   the image is wrong. What they write to stderr while decoding is captured
//   (DecoderMessages) and never reaches the terminal raw:
//   - a message that some of the image data is corrupt or missing (libjpeg's
//     "Corrupt JPEG data: bad Huffman code", "Premature end of JPEG file",
//     any "libpng error") fails the read: "the decoder reports: Corrupt JPEG
//     data: premature end of data segment" (libjpeg would have filled the
//     rest of the image grey, and a board detector sees a board cut off);
//   - any other message (libpng's warnings such as "iCCP: known incorrect
//     sRGB profile", libjpeg's "extraneous bytes before marker 0xd9", which
//     comes after the last image data) leaves the image good: it goes to
//     *warning when `warning` is given, else to stderr as one line
//     "warning: <path>: <message>".
// `imread_flags` are cv::imread's (cv::IMREAD_GRAYSCALE, ...). The file is
// noted as an input of the run (input_files.h). Thread-safe; the decoding
// itself runs one file at a time (the capture redirects the process's file
// descriptor 2), which costs little next to board detection.
bool ReadImageFile(const std::string& path,
                   int imread_flags,
                   cv::Mat* image,
                   std::string* error,
                   std::string* warning = nullptr);

// Runs `run` with file descriptor 2 pointing at an anonymous in-memory file,
// under StandardErrorMutex, and returns what was written there (at most 64
// KiB of it): the text a decoder (libjpeg, libpng, FFmpeg, GStreamer, OpenCV's
// log) would have printed. Without the capture (memfd_create or dup failing:
// no descriptors left) `run` runs as it is and "" is returned.
std::string CaptureStandardError(const std::function<void()>& run);

// Captured decoder text as one line for a message: the lines joined with
// "; ", OpenCV's log prefix ("[ WARN:0@0.011] global <file> (<line>) <function>
// ") and its exception banners ("OpenCV(4.6.0) ...") dropped, characters
// that are not printable ASCII shown as '?', at most 400 characters; "" for
// no text.
std::string OneLineDecoderMessages(const std::string& text);

// The lock ReadImageFile holds while file descriptor 2 points at its capture.
// Code that writes to stderr from several threads while images are read
// (progress bars) holds it too, so that its text is not taken for a
// decoder's.
std::mutex& StandardErrorMutex();

// Decoder messages sorted as ReadImageFile sorts them: `text` is what the
// decoders wrote (lines); *corrupt gets the lines that say image data is
// corrupt or missing, *other the rest, each joined with "; ", trimmed, and
// with characters that are not printable ASCII shown as '?'. For tests.
void SortDecoderMessages(const std::string& text,
                         std::string* corrupt,
                         std::string* other);

// The checks of ReadImageFile on bytes already read ("" when complete, else
// the <what> of its message); for the fuzz harness and tests.
std::string ImageBytesIncomplete(const std::string& bytes);

// The image files of --images: a folder's files with an image extension
// (.png .jpg .jpeg .bmp .tif .tiff .pgm .ppm) or a glob's matches, sorted by
// path; a folder's broken symbolic links with such a name are listed too, so
// that reading them fails naming them. False with *error ("--images: ...":
// --images is the one flag of the apps that takes such a spec) when there
// are none. The image-folder reader the fuzz harness image_folder drives.
bool ListImages(const std::string& spec,
                std::vector<std::string>* paths,
                std::string* error);

}  // namespace calib
