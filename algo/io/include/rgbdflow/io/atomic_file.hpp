// Atomic file output shared by every sink: the bytes go to a temporary file in the
// target directory, which is fsync'ed and renamed onto the final name only when
// every write, fsync and close succeeded. On failure the temporary file is removed,
// so a final name never holds a truncated file (disk full, RLIMIT_FSIZE, Ctrl-C).
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

#include "rgbdflow/io/io_result.hpp"

namespace rgbdflow::io {

/// Writes `bytes` to `path` atomically (creates missing parent directories).
/// Errors name the final path and the errno text: "out/map.ply: write failed: File too large".
IoResult write_file_atomic(const std::string& path, std::string_view bytes);

/// Writes whatever `write` puts on the stream to `path` atomically. An exception of
/// `write` or a failed stream is a failure (the partial temporary file is removed);
/// the exception's text becomes part of the error.
IoResult write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);

/// Checks that `dir` exists (creating it) and that a file can be created in it;
/// the error names the directory and the errno text.
IoResult check_writable_dir(const std::string& dir);

}  // namespace rgbdflow::io
