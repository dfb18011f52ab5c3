#pragma once

#include <optional>
#include <string>

namespace calib {

// The files this process has read as inputs, so that no output replaces one
// (DESIGN: inputs are never modified). Every reader notes what it opens
// (ReadTextFile does; the apps note the images and videos they decode);
// AtomicFileSet::Commit and WriteFileAtomically refuse a target that is one of
// them. A file is identified by its device and inode, so a symbolic link, a
// hard link, "..", or a relative and an absolute path to the same file are
// all the same input. Thread-safe.

// Notes the file at `path` (following symbolic links) as an input, by the
// name it was read under. A path that does not exist is not noted.
void NoteInputFile(const std::string& path);

// The name an input was read under when `path` is (following symbolic links)
// the same file as one noted, else nullopt (also when `path` does not exist).
std::optional<std::string> FindInputFile(const std::string& path);

// Forgets every input noted (for tests).
void ForgetInputFiles();

}  // namespace calib
