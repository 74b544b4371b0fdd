// Where the runtime's warnings go. By default each is one line on stderr; a program
// that owns the terminal (the CLI's progress line) installs a handler that clears
// its own line, prints the warning and redraws. Process-wide and thread-safe.
#pragma once

#include <functional>
#include <string>

namespace rgbdflow {

/// Receives one complete warning line (no trailing newline), e.g.
/// "warning: node 'icp': too few associations".
using WarningHandler = std::function<void(const std::string& line)>;

/// Installs `handler` (an empty one restores the default: the line on stderr).
/// Returns the previous handler. The handler may be called from any thread, with
/// runtime locks held: it must not call back into the executor.
WarningHandler set_warning_handler(WarningHandler handler);

/// Hands `line` to the installed handler (or prints it on stderr).
void print_warning(const std::string& line);

}  // namespace rgbdflow
