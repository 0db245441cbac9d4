#include "levysim/io/log.hpp"

#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace levysim {

namespace {

spdlog::level::level_enum to_spd(LogLevel l) {
  switch (l) {
    case LogLevel::Debug:
      return spdlog::level::debug;
    case LogLevel::Info:
      return spdlog::level::info;
    case LogLevel::Warn:
      return spdlog::level::warn;
    case LogLevel::Error:
      return spdlog::level::err;
    case LogLevel::Off:
      return spdlog::level::off;
  }
  return spdlog::level::info;
}

struct Logger {
  std::mutex m;
  std::atomic<LogLevel> level{LogLevel::Info};   // stderr's
  std::atomic<LogLevel> lowest{LogLevel::Info};  // the lowest any sink takes
  int rank = -1;
  std::shared_ptr<spdlog::sinks::stderr_sink_mt> console =
      std::make_shared<spdlog::sinks::stderr_sink_mt>();
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> file;
  // Not registered with spdlog's registry: levysim's logger is its own, so a program that
  // embeds levysim keeps its spdlog default logger untouched.
  spdlog::logger logger{"levysim", console};

  Logger() {
    logger.set_level(spdlog::level::trace);  // the level is checked in log_message
    patterns();
  }
  void patterns() {
    const std::string who = rank >= 0 ? fmt::format("[rank {}] ", rank) : std::string();
    console->set_pattern(who + "%v");
    if (file)
      file->set_formatter(std::make_unique<spdlog::pattern_formatter>(
          "%Y-%m-%dT%H:%M:%S.%eZ %-7l " + who + "%v", spdlog::pattern_time_type::utc));
  }
};

Logger& the() {
  static Logger l;
  return l;
}

}  // namespace

LogLevel parse_log_level(const std::string& text, const std::string& option) {
  for (LogLevel l :
       {LogLevel::Debug, LogLevel::Info, LogLevel::Warn, LogLevel::Error, LogLevel::Off})
    if (text == to_string(l)) return l;
  throw std::invalid_argument(
      fmt::format("{} {}: must be one of debug, info, warn, error, off", option, text));
}

const char* to_string(LogLevel l) {
  switch (l) {
    case LogLevel::Debug:
      return "debug";
    case LogLevel::Info:
      return "info";
    case LogLevel::Warn:
      return "warn";
    case LogLevel::Error:
      return "error";
    case LogLevel::Off:
      return "off";
  }
  return "?";
}

void set_log_level(LogLevel level) {
  Logger& l = the();
  const std::lock_guard lock(l.m);
  l.level = level;
  l.lowest = l.file ? LogLevel::Debug : level;
}

LogLevel log_console_level() {
  return the().level.load(std::memory_order_relaxed);
}

LogLevel log_level() {
  return the().lowest.load(std::memory_order_relaxed);
}

void set_log_rank(int rank) {
  Logger& l = the();
  const std::lock_guard lock(l.m);
  l.rank = rank;
  l.patterns();
}

void open_log_file(const std::string& path, bool append) {
  Logger& l = the();
  const std::lock_guard lock(l.m);
  std::shared_ptr<spdlog::sinks::basic_file_sink_mt> sink;
  try {
    sink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, !append);
  } catch (const spdlog::spdlog_ex& e) {
    throw std::runtime_error(fmt::format("{}: cannot write the log: {}", path, e.what()));
  }
  if (l.file) std::erase(l.logger.sinks(), l.file);
  l.file = sink;
  l.logger.sinks().push_back(sink);
  l.lowest = LogLevel::Debug;  // the file takes every line, whatever stderr shows
  l.patterns();
}

void close_log_file() {
  Logger& l = the();
  const std::lock_guard lock(l.m);
  if (!l.file) return;
  l.file->flush();
  std::erase(l.logger.sinks(), l.file);
  l.file.reset();
  l.lowest = l.level.load();
}

void log_message(LogLevel level, std::string_view message) {
  Logger& l = the();
  if (level == LogLevel::Off ||
      (level < l.lowest.load(std::memory_order_relaxed) && level != LogLevel::Error))
    return;
  const std::lock_guard lock(l.m);
  // Each sink filters on its own level: stderr at the user's (errors always: a command
  // never fails without saying why), the file at debug.
  l.console->set_level(to_spd(std::min(l.level.load(), LogLevel::Error)));
  l.logger.log(to_spd(level), message);
  if (l.file) l.file->flush();  // a crash or kill leaves the log up to its last line
}

}  // namespace levysim
