// vplpool: command-line entry point. Only this layer turns errors into
// messages and exit codes (0 ok, 2 bad input or usage, 1 other failure).
#include "cli/commands.h"
#include "farm/farm.h"
#include "io/formats/environment_source.h"
#include "io/formats/scene_gen.h"
#include "pipeline/error.h"
#include "pipeline/text.h"

#if VPLPOOL_HAVE_REFERENCE
#include "io/formats/image_any.h"
#endif

#include <CLI/CLI.hpp>

#include <signal.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <new>

namespace {

// What a command printed on stdout is its result: a result that could not be
// written (a full disk, a closed pipe) is a failure, exit code 1, said on stderr.
int finishStdout(int code) {
    errno = 0;
    const bool flushFailed = std::fflush(stdout) != 0;
    const int err = errno;
    if (!flushFailed && !std::ferror(stdout)) return code;
    if (flushFailed && err != 0)
        std::fprintf(stderr, "vplpool: failed: cannot write standard output: %s\n", std::strerror(err));
    else
        std::fprintf(stderr, "vplpool: failed: cannot write standard output (a write to it failed)\n");
    return 1;
}

}  // namespace

constexpr const char* kAllowHelp =
    "DIR: a folder besides the scene's own that its buffer and image URIs may lead into (repeatable)";

constexpr const char* kEffectsHelp =
    "all (every effect the scene calls for), auto (probe the first frame small, skip what adds below "
    "effects_probe's thresholds) or a list to run: indirect,volumes (none = neither)";

constexpr const char* kAnimationHelp =
    "the glTF animation that plays: all (together; the default), its index (inspect lists them) or its name";

constexpr const char* kGroundHelp =
    "visible, shadow_catcher (seen only through the shadows and the bounce it takes: its alpha) or none: a ground "
    "disc at the bounds' bottom";

constexpr const char* kFramesHelp =
    "N (the first N frames), A-B (frames A..B), A-B:STEP (every STEP-th), or a list: 1,5,10-20,30-90:10";

namespace {

// The options that change a config, shared by render and farm: --scene ... --allow-folder.
void addRenderOverrides(CLI::App* cmd, vpl::ConfigOverrides& o) {
    cmd->add_option("--scene", o.scene, "glTF scene (.gltf/.glb), replaces the config's scene");
    cmd->add_option("--animation", o.animation, kAnimationHelp);
    cmd->add_option("--turntable", o.turntable,
                    "N: the object turns once under the camera and lights over N frames (0..N-1)");
    cmd->add_option("--frames", o.frames, kFramesHelp);
    cmd->add_option("--resolution", o.resolution, "WxH, e.g. 640x480");
    cmd->add_option("--mode", o.mode, "direct | rsm | pooled | allsm");
    cmd->add_option("--backend", o.backend, "auto | egl | osmesa");
    cmd->add_option("--out", o.out, "output folder");
    cmd->add_option("--seed", o.seed, "random seed");
    cmd->add_option("--vpls", o.vpls, "VPLs shaded per frame in every mode (pooled: pool + unpooled), 1..4096");
    cmd->add_option("--interleave", o.interleave,
                    "K: each pixel of a KxK block gathers 1/K^2 of the VPLs, a geometry-aware filter combines them (1..8; 1 = all)");
    cmd->add_option("--near-field-rays", o.nearFieldRays,
                    "N: rays per pixel tracing the indirect light closer than the clamp distance (0..64; 0 = off)");
    cmd->add_flag("--exr", o.exr, "also write linear OpenEXR frames beside the PNGs");
    cmd->add_option("--exposure", o.exposure,
                    "auto (metered from the first frame, then held) or an EV: radiance x 2^EV before tone mapping");
    cmd->add_option("--tonemap", o.toneMap, "aces | reinhard | clamp | pbr_neutral");
    cmd->add_option("--background", o.background,
                    "transparent (RGBA frames: PNG straight, EXR premultiplied alpha), environment, or R,G,B (linear radiance)");
    cmd->add_option("--environment", o.environment,
                    "FILE (.exr, .hdr: an equirectangular image), generated:sky or R,G,B (uniform radiance): the environment light");
    cmd->add_option("--ground", o.ground, kGroundHelp);
    cmd->add_option("--ocio", o.ocioConfig,
                    "CONFIG: an OpenColorIO config whose --display and --view replace the tone map in the PNGs");
    cmd->add_option("--display", o.ocioDisplay, "--ocio: the config's display");
    cmd->add_option("--view", o.ocioView, "--ocio: the display's view");
    cmd->add_flag("--no-reuse", o.noReuse,
                  "render every pass on every frame (render.reuse: false); the images are the same bytes");
    cmd->add_option("--effects", o.effects, kEffectsHelp);
    cmd->add_option("--allow-folder", o.allowFolders, kAllowHelp);
}

}  // namespace

int main(int argc, char** argv) {
    using namespace vpl;
    using namespace vpl::cli;
    // A file size limit (ulimit -f) and a closed pipe would otherwise end the
    // process by SIGXFSZ or SIGPIPE with no word and a temporary file left: the
    // write fails with EFBIG or EPIPE instead, which the writers report (a lost
    // message on stderr is only lost; a lost result on stdout is a failure).
    ::signal(SIGXFSZ, SIG_IGN);
    ::signal(SIGPIPE, SIG_IGN);
#if VPLPOOL_HAVE_REFERENCE
    // Environment images (.exr, .hdr) are read through OpenImageIO, which this build links.
    setEnvironmentImageReader(&readEnvironmentImage);
#endif
    CLI::App app{"vplpool: physically lit glTF renders with one-bounce indirect light (RSM VPLs with a buffer pool)"};
    app.require_subcommand(0, 1);
    bool version = false;
    app.add_flag("--version", version, "Print the version, build type and the GL back ends that can be opened");

    RenderOptions render;
    CLI::App* renderCmd =
        app.add_subcommand("render", "Render configs or glTF scenes (or --scene alone) to image sequences");
    renderCmd->add_option("config", render.configs,
                    "YAML config file(s), or glTF scenes (.gltf/.glb) rendered as with --scene; "
                    "none = the embedded configs/default.yaml");
    addRenderOverrides(renderCmd, render.overrides);
    renderCmd->add_flag("--resume", render.resume,
                        "continue the sequence in the output folder: keep its complete frames, render the rest");
    renderCmd->add_option("--check-against", render.check.folder,
                    "DIR of golden frames: compare every frame with the one of the same name (exit 3 past a threshold)");
    renderCmd->add_option("--max-de00", render.check.maxDe00, "--check-against: largest mean CIEDE2000 per frame (PNG)");
    renderCmd->add_option("--max-relmse", render.check.maxRelMse, "--check-against: largest relative MSE per frame (EXR)");
    renderCmd->add_flag("--update-goldens", render.check.update, "--check-against: write this run's frames as the goldens");
    renderCmd->add_flag("--video", render.video,
                        "also encode the finished sequence as video.mp4 (H.264) with ffmpeg, which must be installed");

    ReferenceOptions reference;
    CLI::App* referenceCmd =
        app.add_subcommand("reference", "Path-trace the CPU ground truth of a config (Embree): PNG + EXR frames");
    referenceCmd->add_option("config", reference.configs,
                             "YAML config file(s), or glTF scenes (.gltf/.glb) as with --scene; "
                             "none = the embedded configs/default.yaml");
    referenceCmd->add_option("--scene", reference.overrides.scene, "glTF scene (.gltf/.glb), replaces the config's scene");
    referenceCmd->add_option("--animation", reference.overrides.animation, kAnimationHelp);
    referenceCmd->add_option("--turntable", reference.overrides.turntable,
                    "N: the object turns once under the camera and lights over N frames (0..N-1)");
    referenceCmd->add_option("--frames", reference.overrides.frames, kFramesHelp);
    referenceCmd->add_option("--resolution", reference.overrides.resolution, "WxH, e.g. 640x480");
    referenceCmd->add_option("--out", reference.overrides.out, "output folder (default: the config's folder + _reference)");
    referenceCmd->add_option("--seed", reference.overrides.seed, "random seed");
    referenceCmd->add_option("--background", reference.overrides.background,
                             "transparent (RGBA frames: PNG straight, EXR premultiplied alpha), environment, or R,G,B (linear radiance)");
    referenceCmd->add_option("--environment", reference.overrides.environment,
                             "FILE (.exr, .hdr), generated:sky or R,G,B: the environment light, integrated exactly");
    referenceCmd->add_option("--ground", reference.overrides.ground, kGroundHelp);
    referenceCmd->add_flag("--exr", reference.overrides.exr, "accepted for symmetry with render: EXRs are always written");
    referenceCmd->add_option("--spp", reference.spp, "indirect paths per pixel (with --aa: camera rays per pixel)")
        ->default_val(64);
    referenceCmd->add_option("--bounces", reference.bounces, "diffuse bounces (0 = direct light only)")->default_val(1);
    referenceCmd->add_flag("--aa", reference.aa, "jitter camera rays within each pixel (default: pixel centres)");
    referenceCmd->add_option("--indirect-lights", reference.indirectLights,
                             "all | primary: lights the bounces carry (primary = the GPU's first lit light)")
        ->default_val("all");
    referenceCmd->add_option("--allow-folder", reference.overrides.allowFolders, kAllowHelp);
    referenceCmd->add_option("--bounce-range", reference.bounceRange,
                             "MIN:MAX: count only first bounces whose length over the scene's radius lies in [MIN, MAX) "
                             "(either side may be empty; for isolating near-field light, docs/accuracy.md)");
    referenceCmd->add_option("--indirect-clamp", reference.indirectClamp,
                             "weigh first bounces by min(1, d^2/c^2), c = this times the scene's radius: the GPU's "
                             "indirect_clamp applied to the truth (0 = none)")
        ->default_val(0);
    referenceCmd->add_option("--threads", reference.threads, "worker threads (0 = every core)")->default_val(0);

    SweepOptions sweep;
    CLI::App* sweepCmd = app.add_subcommand(
        "sweep", "Every mode across the config's sweep grid: times, errors against the reference, Pareto plot");
    sweepCmd->add_option("config", sweep.config, "YAML config with a sweep: section")->required();
    sweepCmd->add_option("--scene", sweep.overrides.scene, "glTF scene (.gltf/.glb), replaces the config's scene");
    sweepCmd->add_option("--animation", sweep.overrides.animation, kAnimationHelp);
    sweepCmd->add_option("--frames", sweep.overrides.frames, kFramesHelp);
    sweepCmd->add_option("--resolution", sweep.overrides.resolution, "WxH, e.g. 128x128");
    sweepCmd->add_option("--backend", sweep.overrides.backend, "auto | egl | osmesa");
    sweepCmd->add_option("--out", sweep.overrides.out, "output folder (default: the config's output folder)");
    sweepCmd->add_option("--seed", sweep.overrides.seed, "random seed");
    sweepCmd->add_option("--spp", sweep.spp, "reference samples per pixel (replaces sweep.reference_spp)");

    ChartCommandOptions chart;
    CLI::App* chartCmd = app.add_subcommand(
        "chart", "The colour chart rendered by the reference and every GPU mode: dE00 per patch for every tone map");
    chartCmd->add_option("--resolution", chart.resolution, "WxH (default 144x96)");
    chartCmd->add_option("--spp", chart.spp, "paths per pixel of the reference with one bounce (default 256)");
    chartCmd->add_option("--vpls", chart.vpls, "VPLs per frame of the GPU's indirect modes (default 256)");
    chartCmd->add_option("--backend", chart.backend, "auto | egl | osmesa");
    chartCmd->add_option("--out", chart.out, "write the Markdown report to this file (default: standard output)");

    CompareOptions compare;
    CLI::App* compareCmd = app.add_subcommand(
        "compare", "Image metrics between two images or two folders of frames (exit 3 past a threshold)");
    compareCmd->add_option("A", compare.image, "image or folder under test")->required();
    compareCmd->add_option("B", compare.reference, "reference image or folder")->required();
    compareCmd->add_option("--max-relmse", compare.maxRelMse, "fail (exit 3) when a frame's relative MSE exceeds this");
    compareCmd->add_option("--max-de00", compare.maxDe00, "fail (exit 3) when a frame's mean CIEDE2000 exceeds this");
    compareCmd->add_option("--diff", compare.diff, "write false-colour difference image(s): a .png for two images, a folder for two folders");
    compareCmd->add_flag("--strict", compare.strict,
                         "two folders: refuse (exit 2) a frame that one of them holds and the other does not");

    std::string inspectScene;
    CLI::App* inspectCmd = app.add_subcommand("inspect", "Describe a glTF scene: nodes, meshes, lights, bounds");
    inspectCmd->add_option("scene", inspectScene, "glTF scene (.gltf/.glb) or generated:NAME")->required();
    std::vector<std::string> inspectAllow;
    inspectCmd->add_option("--allow-folder", inspectAllow, kAllowHelp);

    std::string genName, genOut;
    CLI::App* genCmd = app.add_subcommand("generate", "Write one of the project's generated scenes as a Draco .glb");
    std::string genNames;
    for (const std::string& name : vpl::generatedSceneNames()) genNames += (genNames.empty() ? "" : ", ") + name;
    genCmd->add_option("name", genName, "scene name (" + genNames + ")")->required();
    genCmd->add_option("output", genOut, "output .glb file")->required();

    PlanOptions plan;
    CLI::App* planCmd = app.add_subcommand(
        "plan", "Print the effect plan: each effect on or off and why, where it is computed or kept, the work");
    planCmd->add_option("config", plan.configs, "YAML config file(s) or glTF scenes; none = the embedded default config");
    planCmd->add_option("--scene", plan.overrides.scene, "glTF scene (.gltf/.glb), replaces the config's scene");
    planCmd->add_option("--animation", plan.overrides.animation, kAnimationHelp);
    planCmd->add_option("--turntable", plan.overrides.turntable, "N: the object turns once over N frames");
    planCmd->add_option("--frames", plan.overrides.frames, kFramesHelp);
    planCmd->add_option("--resolution", plan.overrides.resolution, "WxH, e.g. 640x480");
    planCmd->add_option("--mode", plan.overrides.mode, "direct | rsm | pooled | allsm");
    planCmd->add_option("--vpls", plan.overrides.vpls, "VPLs shaded per frame, 1..4096");
    planCmd->add_option("--environment", plan.overrides.environment, "FILE, generated:sky or R,G,B: the environment light");
    planCmd->add_option("--ground", plan.overrides.ground, kGroundHelp);
    planCmd->add_flag("--no-reuse", plan.overrides.noReuse, "plan as render --no-reuse renders");
    planCmd->add_option("--effects", plan.overrides.effects, kEffectsHelp);
    planCmd->add_flag("--probe", plan.probe,
                      "also render the first frame at 64x64 with and without the indirect bounce (and volumes) and "
                      "print what each adds, as mean CIEDE2000 (needs a GL back end)");
    planCmd->add_option("--allow-folder", plan.overrides.allowFolders, kAllowHelp);

    CLI::App* farmCmd = app.add_subcommand(
        "farm", "Split sequences into tasks of a few frames for a cluster (Slurm, Kubernetes), then merge them");
    farmCmd->require_subcommand(1);
    FarmOptions farm;
    const auto addFarmJobOptions = [&](CLI::App* cmd) {
        cmd->add_option("config", farm.configs, "YAML config file(s) or glTF scenes, as for render");
        addRenderOverrides(cmd, farm.overrides);
        cmd->add_option("--chunk", farm.chunk, "frames per task (default 12)");
        cmd->add_option("--job-dir", farm.jobFolder,
                        "folder for tasks.json, task.sh, merge.sh and the logs, on storage every node shares "
                        "(default ./vplpool-farm)");
        cmd->add_option("--sbatch", farm.sbatchOptions,
                        "an #SBATCH line for both scripts, e.g. --sbatch=--partition=gpu (repeatable)");
    };
    CLI::App* farmPrepareCmd =
        farmCmd->add_subcommand("prepare", "Write the job folder (tasks, scripts) without submitting it");
    addFarmJobOptions(farmPrepareCmd);
    CLI::App* farmSlurmCmd = farmCmd->add_subcommand(
        "slurm", "Write the job folder and submit it: a Slurm job array of the tasks, then the merge");
    addFarmJobOptions(farmSlurmCmd);
    farmSlurmCmd->add_flag("--wait", farm.wait, "wait for the merge job to end; exit 1 when it failed");
    std::string farmFolder;
    std::optional<int> farmIndex;
    CLI::App* farmTaskCmd = farmCmd->add_subcommand(
        "task", "Render one task of a job (index: the argument, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX)");
    farmTaskCmd->add_option("job_dir", farmFolder, "the job folder")->required();
    farmTaskCmd->add_option("index", farmIndex, "the task's index (0-based)");
    CLI::App* farmMergeCmd = farmCmd->add_subcommand(
        "merge", "Move a job's complete chunks into each config's output folder with the whole sequence's statistics");
    farmMergeCmd->add_option("job_dir", farmFolder, "the job folder")->required();

    CLI::App* testCmd = app.add_subcommand("test", "Run the test suite (use the ./vplpool script at the repository root)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return finishStdout(app.exit(e));
    } catch (const CLI::CallForAllHelp& e) {
        return finishStdout(app.exit(e));
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return finishStdout(2);
    }
    const auto runCommand = [&]() -> int {
        try {
            if (version) return printVersion();
            if (*renderCmd) return runRender(render);
            if (*referenceCmd) return runReference(reference);
            if (*compareCmd) return runCompare(compare);
            if (*sweepCmd) return runSweep(sweep);
            if (*chartCmd) return runChart(chart);
            if (*inspectCmd) return runInspect(inspectScene, inspectAllow);
            if (*planCmd) return runPlan(plan);
            if (*genCmd) return runGenerate(genName, genOut);
            if (*farmPrepareCmd) return runFarmPrepare(farm);
            if (*farmSlurmCmd) return runFarmSlurm(farm);
            if (*farmTaskCmd) return runFarmTask(farmFolder, farmIndex);
            if (*farmMergeCmd) return runFarmMerge(farmFolder);
            if (*testCmd) {
                std::fprintf(stderr,
                             "vplpool: run the tests with the ./vplpool script at the repository root: ./vplpool test\n");
                return 2;
            }
            std::fputs(app.help().c_str(), stdout);
            return 2;
        } catch (const vpl::InputError& e) {
            std::fprintf(stderr, "vplpool: error: %s\n", vpl::printableText(e.what()).c_str());
            return 2;
        } catch (const vpl::RuntimeFailure& e) {
            std::fprintf(stderr, "vplpool: failed: %s\n", vpl::printableText(e.what()).c_str());
            return 1;
        } catch (const std::bad_alloc&) {
            // A last resort: the inputs' sizes are checked against stated limits before allocating.
            const auto used = app.get_subcommands();
            std::fprintf(stderr, "vplpool: failed: out of memory while running `vplpool %s`\n",
                         used.empty() ? "" : used.front()->get_name().c_str());
            return 1;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "vplpool: internal error: %s\n", vpl::printableText(e.what()).c_str());
            return 1;
        }
    };
    return finishStdout(runCommand());
}
