#pragma once
// The one writer of whole files that must never be seen half written (project files, JSON outputs).
#include <string>

namespace rt {

/// Writes `text` to `path` atomically: into a file aside with a unique name in the same folder (same file
/// system), then renamed over `path`. A reader sees the old file or the new one, never part of one, and two
/// writers at once (the app's autosave and a batch job) do not write into one file; nothing is left aside.
/// \throws InputError(path, "cannot write (folder missing or not writable)" / "write failed (disk full?)" /
/// "cannot replace the file: ...").
void writeFileAtomically(const std::string& path, const std::string& text);

}  // namespace rt
