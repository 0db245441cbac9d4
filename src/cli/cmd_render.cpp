// levysim render: a finished run folder to PNG, through the render module.
#include "cli.hpp"
#include "levysim/io/run_io.hpp"

namespace levysim::cli {

namespace {

class RenderCommand final : public Command {
 public:
  explicit RenderCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "render",
            "Render a finished run folder off-screen: top.png, view3d.png (3D), charts.png")) {
    app_->add_option("run", dir_, "Run folder (written with --logs full)")->required();
    add_render_options(app_, args_, "render");
  }
  int run() override {
    render_options(args_);  // every option, and the module, before reading the run
    render_plugin();
    render_to(load_run(dir_), args_, false);
    return 0;
  }

 private:
  std::string dir_;
  RenderArgs args_;
};

}  // namespace

std::unique_ptr<Command> add_render(CLI::App& app) {
  return std::make_unique<RenderCommand>(app);
}

}  // namespace levysim::cli
