// Loads the rendering module (render/plugin.hpp) the first time the CLI draws, so that
// every other command starts without mapping OSMesa, LLVM and FreeType.
#include <dlfcn.h>
#include <fmt/format.h>

#include <filesystem>
#include <mutex>
#include <stdexcept>

#include "cli.hpp"
#include "levysim/version.hpp"

namespace fs = std::filesystem;

namespace levysim::cli {

namespace {

#ifdef LEVYSIM_HAVE_RENDER
// Where the module is: beside the binary in a build tree, in <libdir>/levysim installed
// (LEVYSIM_RENDER_MODULE_REL is that folder relative to the installed binary's).
std::vector<fs::path> candidates() {
  const fs::path exe = executable_dir();
  return {exe / "levysim_render.so", exe / LEVYSIM_RENDER_MODULE_REL / "levysim_render.so"};
}
#endif

RenderPlugin* load() {
#ifndef LEVYSIM_HAVE_RENDER
  throw std::invalid_argument(
      "rendering is not available: this levysim was built with LEVYSIM_RENDER=OFF");
#else
  std::string tried, problems;
  for (const fs::path& p : candidates()) {
    std::error_code ec;
    if (!fs::exists(p, ec)) {
      tried += (tried.empty() ? "" : ", ") + p.lexically_normal().string();
      continue;
    }
    // A module that fails here is reported, and the next place is tried.
    void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      problems += fmt::format("; {}: {}", p.string(), ::dlerror());
      continue;
    }
    auto* entry = reinterpret_cast<RenderPluginEntryFn>(::dlsym(h, "levysim_render_plugin_v1"));
    if (!entry) {
      problems += fmt::format("; {}: not a levysim render module", p.string());
      ::dlclose(h);
      continue;
    }
    const RenderPluginEntry e = entry();
    if (version_string() != e.version) {
      problems += fmt::format("; {} is from levysim {}, this binary is levysim {}", p.string(),
                              e.version, version_string());
      ::dlclose(h);
      continue;
    }
    return e.plugin;  // the module stays loaded for the life of the process
  }
  if (!problems.empty())
    throw std::invalid_argument(fmt::format(
        "rendering is not available{}; reinstall levysim and its render module together",
        problems));
  throw std::invalid_argument(fmt::format(
      "rendering is not available: the render module is not installed (looked for {})", tried));
#endif
}

}  // namespace

RenderPlugin& render_plugin() {
  static std::mutex m;
  static RenderPlugin* plugin = nullptr;
  const std::lock_guard lock(m);
  if (!plugin) plugin = load();
  return *plugin;
}

}  // namespace levysim::cli
