// vplpool: command-line entry point. Only this layer turns errors into
// messages and exit codes (0 ok, 2 bad input or usage, 1 other failure).
#include "cli/commands.h"
#include "pipeline/error.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    using namespace vpl::cli;
    CLI::App app{"vplpool: physically lit glTF renders with one-bounce indirect light (RSM VPLs with a buffer pool)"};
    app.require_subcommand(0, 1);
    bool version = false;
    app.add_flag("--version", version, "Print the version, build type and the GL back ends that can be opened");

    RenderOptions render;
    CLI::App* renderCmd = app.add_subcommand("render", "Render a config (or --scene alone) to an image sequence");
    renderCmd->add_option("config", render.configs, "YAML config file(s); none = the embedded configs/default.yaml");
    renderCmd->add_option("--scene", render.scene, "glTF scene (.gltf/.glb), replaces the config's scene");
    renderCmd->add_option("--frames", render.frames, "N (first N frames) or A-B (frames A..B)");
    renderCmd->add_option("--resolution", render.resolution, "WxH, e.g. 640x480");
    renderCmd->add_option("--mode", render.mode, "direct | rsm | pooled | allsm");
    renderCmd->add_option("--backend", render.backend, "auto | egl | osmesa");
    renderCmd->add_option("--out", render.out, "output folder");
    renderCmd->add_option("--seed", render.seed, "random seed");
    renderCmd->add_option("--vpls", render.vpls, "VPLs shaded per frame in every mode (pooled: pool + unpooled)");
    renderCmd->add_flag("--exr", render.exr, "also write linear OpenEXR frames beside the PNGs");

    std::string inspectScene;
    CLI::App* inspectCmd = app.add_subcommand("inspect", "Describe a glTF scene: nodes, meshes, lights, bounds");
    inspectCmd->add_option("scene", inspectScene, "glTF scene (.gltf/.glb) or generated:NAME")->required();

    std::string genName, genOut;
    CLI::App* genCmd = app.add_subcommand("generate", "Write one of the project's generated scenes as a Draco .glb");
    genCmd->add_option("name", genName, "scene name (relic_room, two_rooms)")->required();
    genCmd->add_option("output", genOut, "output .glb file")->required();

    CLI::App* testCmd = app.add_subcommand("test", "Run the test suite (use the ./vplpool script at the repository root)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;
    }

    try {
        if (version) return printVersion();
        if (*renderCmd) return runRender(render);
        if (*inspectCmd) return runInspect(inspectScene);
        if (*genCmd) return runGenerate(genName, genOut);
        if (*testCmd) {
            std::fprintf(stderr, "vplpool: run the tests with the ./vplpool script at the repository root: ./vplpool test\n");
            return 2;
        }
        std::fputs(app.help().c_str(), stdout);
        return 2;
    } catch (const vpl::InputError& e) {
        std::fprintf(stderr, "vplpool: error: %s\n", e.what());
        return 2;
    } catch (const vpl::RuntimeFailure& e) {
        std::fprintf(stderr, "vplpool: failed: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vplpool: internal error: %s\n", e.what());
        return 1;
    }
}
