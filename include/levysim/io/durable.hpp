#pragma once
/// @file durable.hpp
/// What makes an output durable: temporary files that are known, so that even a second
/// Ctrl-C (which ends the process at once) leaves none behind, and the fsync of a folder
/// after a rename, without which a power cut can forget that the file was renamed.
///
/// The guarantee levysim gives for every file it writes (run folders, sweep outputs,
/// PNGs): the data is fsync'ed before the rename and the folder after it, so once levysim
/// reports a file written it survives a crash or a power cut. sweep.db commits with
/// SQLite's synchronous=FULL (WAL), so a committed trial survives one too.

#include <string>

namespace levysim {

/// Records a temporary file that exists now; forget_temporary() when it is renamed or
/// removed. At most 64 at once are remembered (levysim has one or two open at a time).
void remember_temporary(const std::string& path);
void forget_temporary(const std::string& path);

/// Removes every remembered temporary file. Async-signal-safe (unlink only): for a signal
/// handler that is about to end the process.
void remove_temporaries_now() noexcept;

/// fsync()s the folder holding `path`, so that a rename into it is on disk. Throws
/// std::runtime_error naming the folder if it fails.
void sync_parent_folder(const std::string& path);

}  // namespace levysim
