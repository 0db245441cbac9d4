#pragma once
/// @file log.hpp
/// levysim's one logger (spdlog underneath, not exposed): diagnostics, warnings and
/// progress, by level, to stderr and optionally to a log file in the output folder
/// (run.log, sweep.log). Errors about bad input are not logged here: they are the CLI's
/// one-line messages, printed as they are.
///
/// stderr lines are the message alone (under MPI prefixed `[rank N] `); file lines carry
/// a UTC timestamp, the level and the rank. Thread-safe.

#include <fmt/format.h>

#include <string>
#include <string_view>
#include <utility>

namespace levysim {

enum class LogLevel { Debug, Info, Warn, Error, Off };

/// "debug", "info", "warn", "error", "off"; throws std::invalid_argument naming `option`.
LogLevel parse_log_level(const std::string& text, const std::string& option = "--log-level");
const char* to_string(LogLevel level);

/// stderr shows lines at `level` and above (default Info); the log file takes every line.
void set_log_level(LogLevel level);
/// The lowest level any destination takes now (lines below it are not even formatted).
LogLevel log_level();
/// What stderr shows (set_log_level's). Errors that end a command show even under Off.
LogLevel log_console_level();
/// Under MPI: every line names this rank (negative: none, the default).
void set_log_rank(int rank);
/// Also writes each line, debug included, to `path` (truncated first unless `append`;
/// written as it goes, so a long run can be followed with tail -f) until close_log_file().
/// Throws std::runtime_error when the file cannot be opened.
void open_log_file(const std::string& path, bool append = false);
void close_log_file();

void log_message(LogLevel level, std::string_view message);

template <class... A>
void log_debug(fmt::format_string<A...> f, A&&... a) {
  if (log_level() <= LogLevel::Debug)
    log_message(LogLevel::Debug, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void log_info(fmt::format_string<A...> f, A&&... a) {
  if (log_level() <= LogLevel::Info)
    log_message(LogLevel::Info, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void log_warn(fmt::format_string<A...> f, A&&... a) {
  if (log_level() <= LogLevel::Warn)
    log_message(LogLevel::Warn, fmt::format(f, std::forward<A>(a)...));
}
template <class... A>
void log_error(fmt::format_string<A...> f, A&&... a) {
  log_message(LogLevel::Error, fmt::format(f, std::forward<A>(a)...));
}

}  // namespace levysim
