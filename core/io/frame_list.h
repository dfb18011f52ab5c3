#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace calib {

// The RGB + depth + thermal image triplets of calib_thermal: one `--frames`
// value "rgb,depth,thermal", or a `--frames_list` file with one such triplet
// per line (docs/formats.md, "Frame lists"):
//
//   # rgb,depth,thermal
//   frame_000_rgb.png,frame_000_depth.png,frame_000_thermal.png
//   rgb/001.jpg, depth/001.png, thermal/001.jpg   # spaces around paths: fine
//   /data/rgb/002.jpg  /data/depth/002.png  /data/thermal/002.jpg  # no ','
//
// Field rules (both readers): a line (a value) with at least one ',' is split
// at every ',' and must give exactly 3 fields; spaces and tabs around each
// field are trimmed ('\r', '\v', '\f' count as spaces as in text_parsing.cc),
// spaces inside a field are part of the path ("my photos/a.png"). A line
// without any ',' is split at runs of whitespace instead and must then give
// exactly 3 fields. An empty field is an error. Paths are bytes: no quoting,
// no escapes, no '~' expansion, no normalisation; whether the files exist is
// not checked here.
//
// Comments (ParseFrameList only): a '#' starts a comment, running to the end
// of the line, when it is the first non-space character of the line or when it
// follows a space or tab (or '\r', '\v', '\f'); a '#' after any other
// character is part of a path.
// So "a#1.png,b.png,c.png" is three paths, "a.png,b.png,c.png  # frame 1" is a
// triplet with a comment, and a path in which '#' follows a space ("shot
// #1.png") cannot be written in a list (it is cut there, and the line then
// usually has too few fields).
//
// Errors are one line and nothing here throws: "<path>:<line>: <what is
// wrong>: '<the line>'" for a line (the line quoted through PrintableText of
// core/io/text_parsing.h), "<path>: <what is wrong>" for the file as a whole.

// One frame: the paths of its three images.
struct FrameTriplet {
  std::string rgb, depth, thermal;  // paths as resolved (see ParseFrameList)
  int line = 0;  // 1-based line in the list file (0 for --frames)
};

// Parses the content of a frame list file: one triplet per line under the
// field and comment rules above; blank and comment-only lines are skipped; LF
// or CRLF line ends; a leading UTF-8 byte order mark is ignored. A relative
// path is resolved against `base_dir` (normally the list file's folder):
// base_dir + "/" + path (one '/' when base_dir already ends with one); an
// absolute path (starting with '/') and every path when base_dir is "" are kept
// as given. `path` is used only in messages. False, with *error, on:
//   - a wrong number of fields: "<path>:3: expected 3 paths rgb,depth,thermal,
//     found 2: 'a.png,b.png'";
//   - an empty field: "<path>:3: the depth path (field 2) is empty:
//     'a.png,,c.png'";
//   - a NUL byte anywhere in a line (comments included): "<path>:3: NUL byte
//     in the line: 'a.png\x00,...'";
//   - more than 10000 frames: "<path>:<line of frame 10001>: more than 10000
//     frames: '...'";
//   - content larger than 1 MiB (1048576 bytes): "<path>: 2000000 bytes, more
//     than the 1 MiB a frame list may have";
//   - no frame at all: "<path>: no frames (one rgb,depth,thermal line per
//     frame)".
// The first bad line is reported. *frames is only written on success (frames
// in file order, `line` set), *error only on failure; neither may be null.
bool ParseFrameList(std::string_view content,
                    const std::string& path,
                    const std::string& base_dir,
                    std::vector<FrameTriplet>* frames,
                    std::string* error);

// Parses one `--frames` value "rgb,depth,thermal" under the field rules above:
// no comments ('#' is part of a path), no base folder (paths as given), line =
// 0. False, with *error = "'<value>': expected 3 paths rgb,depth,thermal
// separated by commas" (value through PrintableText) for a wrong number of
// fields, "'<value>': the thermal path (field 3) is empty" for an empty field
// and "'<value>': NUL byte or newline in the value" for those; *frame is only
// written on success, *error only on failure; neither may be null.
bool ParseFrameTriplet(std::string_view value,
                       FrameTriplet* frame,
                       std::string* error);

// True when FrameListToText can write `path` so that ParseFrameList (base_dir
// "") reads it back unchanged: not empty; no ',', '\n' or NUL byte; no leading
// or trailing space, tab, '\r', '\v' or '\f'; no leading '#' and no '#' right
// after a space, tab, '\r', '\v' or '\f' (it would start a comment).
bool CanWriteFramePath(std::string_view path);

// The frame list text of `frames`: a first line "# rgb,depth,thermal", then one
// line "rgb,depth,thermal\n" per frame (no spaces added), paths written as they
// are (not made relative to anything; `line` is ignored). ParseFrameList with
// base_dir "" reads it back to the same paths, frame i on line i + 2. CHECKs
// CanWriteFramePath for every path (a path that cannot be read back is a
// caller's bug, not data). An empty `frames` gives only the first line, which
// ParseFrameList refuses ("no frames"). Used by calib_synth for frames.txt.
std::string FrameListToText(const std::vector<FrameTriplet>& frames);

}  // namespace calib
