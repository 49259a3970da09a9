// vplpool-bench: frame times of the VPL modes side by side, in one process
// and one GL context, so ratios compare like with like.
//
//   modes:  rsm, pooled and allsm at the same VPL count on each scene; the
//           primary light moves every frame (a small circle across its beam,
//           one turn per 36 frames), so the pool churns as in an animation:
//           a static light would leave pooled with nothing to do. Pooled and
//           allsm again with every caster drawn into every VPL shadow face
//           (no caster culling), and whether their last frames are the same.
//   tiling: pooled with tiled against per-pixel gathering at a large
//           resolution, and the largest difference between their images.
//   gather: the default render (configs/default.yaml: its scene, camera,
//           light path, resolution and settings) with render.interleave
//           k = 1..4, and the floor: a per-pixel loop that only reads each
//           VPL's position and flux and adds N.L / d^2 (no visibility).
//           Each k's image against k = 1's: relative MSE and mean ratio.
//   replay: the same render's frames rendered whole against stepped with
//           Renderer::advance (the pool step alone, as chunks, --resume and
//           frame selections step over frames they do not write), and what
//           the first frame drawn after the steps costs above its twin.
//   environment: the same render with the project's sky (generated:sky) as an
//           environment light at render.environment_lights 16, 32 (the
//           default) and 64 against the config's own lights alone, on the
//           config's sequence and again on a turntable (every environment
//           light moving each frame: shadow maps and RSMs drawn anew).
//   skinning: a skinned grid of 29,768 triangles (two joints bending it,
//           pipeline/motion.h) in pooled mode: frames whose joints move
//           against the same grid with its joints still, the same grid
//           morphed instead (one target, its weight animated), and the CPU
//           deformation alone (deformVertices) per frame, skin and morph.
//
// Frames are interleaved (frame k of every variant, then frame k+1) so that
// load from elsewhere on the machine hits every variant alike; warm-up frames
// (shader compilation, the pool's initial fill) are dropped; the medians of
// the rest are reported. Links gpu/, io/ (glTF + Draco) and pipeline/ only,
// so it runs where the CLI's OpenImageIO and Embree are not installed.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/config_yaml.h"
#include "io/formats/scene_source.h"
#include "io/sys/host_info.h"
#include "pipeline/error.h"
#include "pipeline/frame.h"
#include "pipeline/metrics.h"
#include "pipeline/motion.h"
#include "pipeline/render_limits.h"

#include <CLI/CLI.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace vpl;

struct Options {
    std::vector<std::string> scenes;
    std::string resolution = "512x512";
    std::string tilingResolution = "1920x1080";
    int vpls = 256;
    int unpooled = 32;
    int maxAdded = 8;
    // L = U: with a full pool a frame adds only as many VPLs as it removes, so
    // U = 8 renders 8 new shadow maps a frame only when 8 are retired.
    int minRemoved = 8;
    int frames = 8;
    int warmup = 2;
    int tilingFrames = 3;
    std::string backend = "auto";
    std::string only;  // "", "modes", "tiling", "gather", "replay", "environment" or "skinning"
    std::string config = VPLPOOL_BENCH_DEFAULT_CONFIG;  // the gather bench's render
    int gatherFrames = 6;
    int replayFrames = 12;
    int skinFrames = 4;
    int environmentFrames = 4;
    std::string csv;
};

void parseResolution(const std::string& spec, int& w, int& h) {
    if (std::sscanf(spec.c_str(), "%dx%d", &w, &h) != 2 || w < 1 || h < 1 || w > 16384 || h > 16384)
        throw InputError(SourceLoc{"--resolution"}, "expected WxH, got '" + spec + "'");
}

// The default scenes: the Cornell box with its spot light and the statue
// scan, from $VPLPOOL_SCENES or the folder configured at build time.
std::vector<std::string> defaultScenes() {
    const char* env = std::getenv("VPLPOOL_SCENES");
    const fs::path dir = env && *env ? fs::path(env) : fs::path(VPLPOOL_BENCH_SCENES);
    const fs::path cornell = dir / "cornell_box" / "CornellBox_spot.glb";
    const fs::path statue = dir / "statue_bust_man_wreath" / "BustManWreath.glb";
    if (!fs::exists(cornell) || !fs::exists(statue))
        throw InputError(SourceLoc{dir.string()},
                         "the default scenes (cornell_box/CornellBox_spot.glb, statue_bust_man_wreath/BustManWreath.glb) "
                         "are not there: set VPLPOOL_SCENES or pass --scene");
    return {cornell.string(), statue.string()};
}

// Moves the first lit light on a small circle across its beam (radius 5% of
// the scene's bounding radius; directional lights tilt by 2 degrees), one turn
// per 36 frames.
void moveLight(FrameSetup& frame, const Bounds& bounds, int index) {
    for (auto& l : frame.lights) {
        if (l.intensity <= 0.f) continue;
        const glm::vec3 d = glm::normalize(l.direction);
        const glm::vec3 a = std::abs(d.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        const glm::vec3 u = glm::normalize(glm::cross(d, a)), v = glm::cross(d, u);
        const float phase = glm::two_pi<float>() * float(index) / 36.f;
        const glm::vec3 offset = u * std::cos(phase) + v * std::sin(phase);
        if (l.type == LightType::Directional)
            l.direction = glm::normalize(d + offset * std::tan(glm::radians(2.f)));
        else
            l.position += offset * (0.05f * bounds.radius());
        return;
    }
}

struct Variant {
    std::string name;
    RenderSettings settings;
    std::unique_ptr<gpu::Renderer> renderer;
    std::vector<double> frameMs;
    std::map<std::string, std::vector<double>> passMs;
    std::vector<double> shadowMaps;
    gpu::RenderedFrame last;
};

// Renders warmup + frames frames of every variant, interleaved.
void runInterleaved(std::vector<Variant>& variants, const Scene& scene, const Config& cfg, int warmup, int frames) {
    for (int f = 0; f < warmup + frames; ++f) {
        FrameSetup setup = resolveFrame(scene, cfg, 0);
        setup.frame = f;
        moveLight(setup, scene.bounds, f);
        for (auto& v : variants) {
            gpu::RenderedFrame out = v.renderer->render(setup);
            if (f >= warmup) {
                v.frameMs.push_back(out.frameMs);
                for (const auto& [pass, ms] : out.passMs) v.passMs[pass].push_back(ms);
                v.shadowMaps.push_back(out.pool.shadowMaps);
            }
            v.last = std::move(out);
        }
        std::fprintf(stderr, "\r  frame %d/%d", f + 1, warmup + frames);
        std::fflush(stderr);
    }
    std::fputc('\n', stderr);
}

double passMedian(const Variant& v, const char* pass) {
    auto it = v.passMs.find(pass);
    return it == v.passMs.end() ? 0.0 : median(it->second);
}

struct Row {
    std::string bench, scene, resolution, variant;
    double frameMs, indirectMs, vplShadowMs, validationMs, rsmMs, shadowMaps;
};

Row rowOf(const std::string& bench, const std::string& scene, int w, int h, const Variant& v) {
    return {bench, scene, std::to_string(w) + "x" + std::to_string(h), v.name, median(v.frameMs),
            passMedian(v, "indirect"), passMedian(v, "vpl_shadow"), passMedian(v, "validation"),
            passMedian(v, "rsm"), median(v.shadowMaps)};
}

// The default render's gather: k = 1..4 and the floor, interleaved frames of
// the config's own sequence (its light path moves the pool as a user sees it).
std::string benchGather(const Options& o, Backend backend, std::vector<Row>& rows) {
    const Config cfg = loadConfigFile(o.config);
    const Scene scene = loadScene(cfg.scenePath);
    validateConfigAgainstScene(scene, cfg);
    const std::string name = fs::path(o.config).filename().string();
    std::fprintf(stderr, "vplpool-bench: %s, gather at %dx%d\n", name.c_str(), cfg.width, cfg.height);
    // vs[0]: the floor; vs[1]: k = 1 tiled, the defaults before interleaving
    // (the comparison's base); vs[2]: k = 1 per pixel; then k = 2..4 tiled
    // and per pixel.
    struct Kind {
        int k;
        bool tiled, floor;
    };
    std::vector<Kind> kinds = {{1, false, true}, {1, true, false}, {1, false, false}};
    for (int k = 2; k <= 4; ++k) kinds.push_back({k, true, false}), kinds.push_back({k, false, false});
    std::vector<Variant> vs;
    for (const Kind& kind : kinds) {
        Variant v;
        v.name = kind.floor ? "floor (per pixel, no visibility)"
                            : "k=" + std::to_string(kind.k) + (kind.tiled ? " tiled" : " per-pixel");
        v.settings = cfg.render;
        v.settings.backend = backend;
        v.settings.interleave = kind.k;
        v.settings.tiled = kind.tiled;
        v.renderer = std::make_unique<gpu::Renderer>(scene, v.settings, cfg.width, cfg.height);
        if (kind.floor) v.renderer->useGatherFloorForBench();
        vs.push_back(std::move(v));
    }
    std::vector<RadianceErrors> errors(vs.size());
    std::vector<double> energy(vs.size(), 0);
    const int total = std::min(cfg.frames.count(), 2 + o.gatherFrames);
    for (int f = 0; f < total; ++f) {
        const FrameSetup setup = resolveFrame(scene, cfg, cfg.frames.start + f);
        for (auto& v : vs) {
            gpu::RenderedFrame out = v.renderer->render(setup);
            if (f >= 2) {
                v.frameMs.push_back(out.frameMs);
                for (const auto& [pass, ms] : out.passMs) v.passMs[pass].push_back(ms);
                v.shadowMaps.push_back(out.pool.shadowMaps);
            }
            v.last = std::move(out);
        }
        // Each k's frame against k = 1's (vs[1]), over the measured frames.
        if (f >= 2)
            for (std::size_t i = 2; i < vs.size(); ++i) {
                const auto& a = vs[i].last.linearRgb;
                const auto& b = vs[1].last.linearRgb;
                errors[i].add(a, b);
                double sa = 0, sb = 0;
                for (std::size_t j = 0; j < a.size(); ++j) sa += a[j], sb += b[j];
                energy[i] += (sb > 0 ? sa / sb : 1.0) / (total - 2);
            }
        std::fprintf(stderr, "\r  frame %d/%d", f + 1, total);
        std::fflush(stderr);
    }
    std::fputc('\n', stderr);
    const std::string res = std::to_string(cfg.width) + "x" + std::to_string(cfg.height);
    for (const auto& v : vs) rows.push_back(rowOf("gather", name, cfg.width, cfg.height, v));
    std::string out;
    char buf[512];
    const double k1 = median(vs[1].frameMs);
    const auto isConfigs = [&](const Kind& kind) {
        return !kind.floor && kind.k == cfg.render.interleave && kind.tiled == cfg.render.tiled;
    };
    // Frame times only: llvmpipe's timer for a per-pixel draw reads near zero (see tiling).
    for (std::size_t i = 2; i < vs.size(); ++i) {
        std::snprintf(buf, sizeof buf,
                      "- %s %s %s%s: %.2fx faster per frame than k=1 tiled; image against it: relative MSE %.3g, "
                      "mean ratio %.4f\n",
                      name.c_str(), res.c_str(), vs[i].name.c_str(), isConfigs(kinds[i]) ? " (the config's)" : "",
                      k1 / median(vs[i].frameMs), errors[i].relMse(), energy[i]);
        out += buf;
    }
    std::snprintf(buf, sizeof buf, "- %s %s: k=1 tiled / floor = %.2fx frame time\n", name.c_str(), res.c_str(),
                  k1 / median(vs[0].frameMs));
    return out + buf;
}

// Frames of the config's sequence rendered by one renderer and stepped by
// another (interleaved); then a third steps them all and renders the next one.
std::string benchReplay(const Options& o, Backend backend, std::vector<Row>& rows) {
    Config cfg = loadConfigFile(o.config);
    cfg.render.mode = RenderMode::Pooled;
    const Scene scene = loadScene(cfg.scenePath);
    validateConfigAgainstScene(scene, cfg);
    const std::string name = fs::path(o.config).filename().string();
    const int total = std::min(cfg.frames.count() - 1, 2 + o.replayFrames);
    if (total < 3) throw InputError(SourceLoc{o.config}, "the replay bench needs a sequence of at least 4 frames");
    std::fprintf(stderr, "vplpool-bench: %s, rendered against stepped frames at %dx%d\n", name.c_str(), cfg.width,
                 cfg.height);
    RenderSettings settings = cfg.render;
    settings.backend = backend;
    std::vector<Variant> vs(3);
    vs[0].name = "frame rendered (render)";
    vs[1].name = "frame stepped (advance)";
    vs[2].name = "first frame rendered after the steps";
    for (auto& v : vs) {
        v.settings = settings;
        v.renderer = std::make_unique<gpu::Renderer>(scene, settings, cfg.width, cfg.height);
    }
    for (int f = 0; f < total; ++f) {
        const FrameSetup setup = resolveFrame(scene, cfg, cfg.frames.start + f);
        for (int i = 0; i < 2; ++i) {
            gpu::RenderedFrame out = i == 0 ? vs[0].renderer->render(setup) : vs[1].renderer->advance(setup);
            if (f >= 2) {
                vs[i].frameMs.push_back(out.frameMs);
                for (const auto& [pass, ms] : out.passMs) vs[i].passMs[pass].push_back(ms);
                vs[i].shadowMaps.push_back(out.vplShadowMapsDrawn);
            }
        }
        vs[2].renderer->advance(setup);
        std::fprintf(stderr, "\r  frame %d/%d", f + 1, total);
        std::fflush(stderr);
    }
    std::fputc('\n', stderr);
    // Frame `total`: rendered whole after rendering the ones before, and after stepping them.
    const FrameSetup next = resolveFrame(scene, cfg, cfg.frames.start + total);
    const gpu::RenderedFrame twin = vs[0].renderer->render(next);
    const gpu::RenderedFrame after = vs[2].renderer->render(next);
    vs[2].frameMs = {after.frameMs};
    for (const auto& [pass, ms] : after.passMs) vs[2].passMs[pass] = {ms};
    vs[2].shadowMaps = {double(after.vplShadowMapsDrawn)};
    for (const auto& v : vs) rows.push_back(rowOf("replay", name, cfg.width, cfg.height, v));
    const double rendered = median(vs[0].frameMs), stepped = median(vs[1].frameMs);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "- %s %dx%d: a stepped frame costs %.2f ms against %.1f ms rendered (1/%.0f); the first frame "
                  "rendered after %d steps draws %d VPL shadow maps (its twin %d): %.1f ms against %.1f ms; same "
                  "image: %s\n",
                  name.c_str(), cfg.width, cfg.height, stepped, rendered, rendered / stepped, total,
                  after.vplShadowMapsDrawn, twin.vplShadowMapsDrawn, after.frameMs, twin.frameMs,
                  after.linearRgb == twin.linearRgb ? "yes, byte for byte" : "NO");
    return buf;
}

// A grid of cells x cells quads over x in [0, 2], y in [0, 1] (z = 0, facing +z),
// skinned to two joints that bend it about x = 1: joint 1 turns 90 degrees about
// +z over the first second. Over a floor, under a spot. `morphed`: unskinned
// instead, with one morph target (a wave of 0.3 in z) whose weight goes from 0
// to 1 over the first second.
Scene skinnedGrid(int cells, bool morphed) {
    Scene s;
    s.sourcePath = "generated:skinned_grid";
    Material grey;
    grey.baseColorFactor = glm::vec4(0.8f, 0.8f, 0.8f, 1.f);
    s.materials.push_back(grey);
    Primitive floor;
    floor.positions = {{-2, -0.5f, 2}, {4, -0.5f, 2}, {4, -0.5f, -2}, {-2, -0.5f, -2}};
    floor.normals.assign(4, glm::vec3(0, 1, 0));
    floor.indices = {0, 1, 2, 0, 2, 3};
    floor.material = 0;
    s.nodes.resize(3);
    s.nodes[0].mesh = 0;
    s.nodes[0].skin = 0;
    s.nodes[1].children = {2};
    s.nodes[2].parent = 1;
    s.nodes[2].translation = {1, 0, 0};
    s.rootNodes = {0, 1};
    Skin skin;
    skin.joints = {1, 2};
    skin.inverseBind = {glm::mat4(1.f), glm::translate(glm::mat4(1.f), glm::vec3(-1, 0, 0))};
    s.skins.push_back(skin);
    Primitive grid;
    grid.node = 0;
    grid.skin = 0;
    grid.material = 0;
    grid.influences = 4;
    for (int y = 0; y <= cells; ++y)
        for (int x = 0; x <= cells; ++x) {
            const float px = 2.f * float(x) / float(cells), py = float(y) / float(cells);
            grid.bindPositions.push_back({px, py, 0.f});
            grid.bindNormals.push_back({0, 0, 1});
            const float w1 = std::clamp((px - 0.8f) / 0.4f, 0.f, 1.f);
            grid.jointIndices.insert(grid.jointIndices.end(), {0, 1, 0, 0});
            grid.jointWeights.insert(grid.jointWeights.end(), {1.f - w1, w1, 0.f, 0.f});
        }
    const auto at = [&](int x, int y) { return std::uint32_t(y * (cells + 1) + x); };
    for (int y = 0; y < cells; ++y)
        for (int x = 0; x < cells; ++x)
            grid.indices.insert(grid.indices.end(),
                                {at(x, y), at(x + 1, y), at(x + 1, y + 1), at(x, y), at(x + 1, y + 1), at(x, y + 1)});
    deformVertices(grid, {}, skinMatrices(s, 0.f, true)[0], grid.positions, grid.normals, grid.tangents);
    if (morphed) {
        grid.skin = -1;
        grid.influences = 0;
        grid.jointIndices.clear();
        grid.jointWeights.clear();
        s.nodes[0].skin = -1;
        s.skins.clear();
        MorphTarget wave;
        for (const auto& v : grid.bindPositions) wave.positions.push_back({0.f, 0.f, 0.3f * std::sin(3.14159265f * v.x)});
        grid.morphTargets = {wave};
        grid.morphWeights = {0.f};
    }
    s.primitives = {floor, grid};
    Animation a;
    AnimationSampler turn;
    turn.timesSec = {0.f, 1.f};
    const glm::quat q = glm::angleAxis(glm::radians(90.f), glm::vec3(0, 0, 1));
    turn.values = {glm::vec4(0, 0, 0, 1), glm::vec4(q.x, q.y, q.z, q.w)};
    a.samplers.push_back(turn);
    if (morphed) {
        AnimationSampler weight;
        weight.timesSec = {0.f, 1.f};
        weight.weightCount = 1;
        weight.weights = {0.f, 1.f};
        a.samplers = {weight};
        a.morphChannels.push_back(MorphChannel{0, 0});
    } else {
        a.channels.push_back(AnimationChannel{0, 2, AnimationPath::Rotation});
    }
    a.durationSec = 1.f;
    s.animations.push_back(a);
    for (auto& p : s.primitives) {
        p.bounds = Bounds();
        for (const auto& v : p.positions) p.bounds.extend(v);
        s.bounds.extend(p.bounds);
    }
    s.bounds.extend(boundsOverMotion(s));
    return s;
}

// The config's render with the sky as an environment light at three light
// counts against its own lights alone; still and on a turntable.
std::string benchEnvironment(const Options& o, Backend backend, std::vector<Row>& rows) {
    const Config base = loadConfigFile(o.config);
    const Scene plain = loadScene(base.scenePath);
    Scene sky = plain;
    sky.environment = std::make_shared<const Environment>(skyEnvironment(256, 128));
    const std::string name = fs::path(o.config).filename().string();
    std::fprintf(stderr, "vplpool-bench: %s, the environment light at %dx%d\n", name.c_str(), base.width, base.height);
    const int counts[] = {0, 16, 32, 64};  // 0: no environment
    std::string out;
    char buf[512];
    for (bool turning : {false, true}) {
        std::vector<Variant> vs;
        std::vector<Config> cfgs;
        for (int n : counts) {
            Config c = base;
            c.render.backend = backend;
            c.environment.present = n > 0;
            c.render.environmentLights = n > 0 ? n : c.render.environmentLights;
            c.turntable.enabled = turning;  // still: the config's own turntable too is off
            c.turntable.periodFrames = 72.0;
            Variant v;
            v.name = (n > 0 ? "sky, " + std::to_string(n) + " environment lights" : std::string("the config's lights")) +
                     (turning ? ", turntable" : "");
            v.settings = c.render;
            v.renderer = std::make_unique<gpu::Renderer>(n > 0 ? sky : plain, v.settings, base.width, base.height);
            vs.push_back(std::move(v));
            cfgs.push_back(c);
        }
        const int total = std::min(base.frames.count(), 2 + o.environmentFrames);
        for (int f = 0; f < total; ++f) {
            for (std::size_t i = 0; i < vs.size(); ++i) {
                const FrameSetup setup = resolveFrame(counts[i] > 0 ? sky : plain, cfgs[i], base.frames.start + f);
                gpu::RenderedFrame r = vs[i].renderer->render(setup);
                if (f >= 2) {
                    vs[i].frameMs.push_back(r.frameMs);
                    for (const auto& [pass, ms] : r.passMs) vs[i].passMs[pass].push_back(ms);
                    vs[i].shadowMaps.push_back(r.pool.shadowMaps);
                }
            }
            std::fprintf(stderr, "\r  frame %d/%d", f + 1, total);
            std::fflush(stderr);
        }
        std::fputc('\n', stderr);
        for (const auto& v : vs) rows.push_back(rowOf("environment", name, base.width, base.height, v));
        const double without = median(vs[0].frameMs);
        std::snprintf(buf, sizeof buf,
                      "- %s %dx%d%s: the sky at 16 / 32 / 64 environment lights = %.2fx / %.2fx / %.2fx the frame time "
                      "of the config's lights alone (%.1f ms)\n",
                      name.c_str(), base.width, base.height, turning ? " on a turntable" : "",
                      median(vs[1].frameMs) / without, median(vs[2].frameMs) / without, median(vs[3].frameMs) / without,
                      without);
        out += buf;
    }
    return out;
}

std::string benchSkinning(const Options& o, Backend backend, const RenderSettings& counts, int w, int h,
                          std::vector<Row>& rows) {
    const Scene scene = skinnedGrid(122, false), morphScene = skinnedGrid(122, true);
    Config cfg;
    cfg.width = w, cfg.height = h;
    cfg.camera.kind = CameraSpec::Kind::LookAt;
    cfg.camera.position = {1.f, 1.2f, 3.5f};
    cfg.camera.target = {1.f, 0.4f, 0.f};
    cfg.gltfLights = false;
    LightSpec spot;
    spot.name = "spot";
    spot.type = LightType::Spot;
    spot.position = {1.f, 2.5f, 2.f};
    spot.target = {1.f, 0.f, 0.f};
    spot.intensity = 20.f;
    spot.innerConeRad = glm::radians(40.f);
    spot.outerConeRad = glm::radians(60.f);
    cfg.lights.push_back(spot);
    cfg.frames.fps = 24.f;
    cfg.render = counts;
    cfg.render.backend = backend;
    std::fprintf(stderr, "vplpool-bench: skinned grid of %zu triangles, joints moving against still, at %dx%d\n",
                 scene.triangleCount(), w, h);
    std::vector<Variant> vs(3);
    vs[0].name = "skinned, joints moving";
    vs[1].name = "skinned, joints still";
    vs[2].name = "morphed, weight moving";
    for (std::size_t i = 0; i < vs.size(); ++i) {
        vs[i].settings = cfg.render;
        vs[i].renderer = std::make_unique<gpu::Renderer>(i == 2 ? morphScene : scene, vs[i].settings, w, h);
    }
    std::vector<double> deformMs, morphMs;
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec4> tangents;
    const int total = 2 + o.skinFrames;
    for (int f = 0; f < total; ++f) {
        for (int i = 0; i < 3; ++i) {
            FrameSetup setup = resolveFrame(i == 2 ? morphScene : scene, cfg, i == 1 ? 0 : f);
            setup.frame = f;
            gpu::RenderedFrame out = vs[std::size_t(i)].renderer->render(setup);
            if (f >= 2) {
                vs[std::size_t(i)].frameMs.push_back(out.frameMs);
                for (const auto& [pass, ms] : out.passMs) vs[std::size_t(i)].passMs[pass].push_back(ms);
                vs[std::size_t(i)].shadowMaps.push_back(out.vplShadowMapsDrawn);
            }
        }
        const auto t0 = std::chrono::steady_clock::now();
        deformVertices(scene.primitives[1], {}, skinMatrices(scene, float(f) / cfg.frames.fps)[0], positions, normals, tangents);
        if (f >= 2) deformMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        const auto t1 = std::chrono::steady_clock::now();
        deformVertices(morphScene.primitives[1], primitiveMorphWeights(morphScene, float(f) / cfg.frames.fps)[1], {},
                       positions, normals, tangents);
        if (f >= 2) morphMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
        std::fprintf(stderr, "\r  frame %d/%d", f + 1, total);
        std::fflush(stderr);
    }
    std::fputc('\n', stderr);
    for (std::size_t i = 0; i < vs.size(); ++i)
        rows.push_back(rowOf("skinning", i == 2 ? "morphed_grid" : "skinned_grid", w, h, vs[i]));
    char buf[1024];
    std::snprintf(buf, sizeof buf,
                  "- skinned grid (%zu triangles) %dx%d pooled: a frame whose joints move %.1f ms against %.1f ms with "
                  "them still (kept whole); of the moving frame, drawing every pooled VPL's shadow map again (%.0f "
                  "maps) %.1f ms, the CPU deformation %.2f ms\n"
                  "- the same grid morphed (one target): a frame whose weight moves %.1f ms, drawing the VPL maps "
                  "again %.1f ms, the CPU deformation %.2f ms\n",
                  scene.triangleCount(), w, h, median(vs[0].frameMs), median(vs[1].frameMs), median(vs[0].shadowMaps),
                  passMedian(vs[0], "vpl_shadow"), median(deformMs), median(vs[2].frameMs),
                  passMedian(vs[2], "vpl_shadow"), median(morphMs));
    return buf;
}

int run(const Options& o) {
    int w = 0, h = 0, tw = 0, th = 0;
    parseResolution(o.resolution, w, h);
    parseResolution(o.tilingResolution, tw, th);
    RenderSettings counts;  // the VPL counts every mode is run with, pooled included
    counts.mode = RenderMode::Pooled;
    counts.vplCount = o.vpls;
    counts.vplCountWhere = SourceLoc{"--vpls"};
    counts.unpooledVpls = o.unpooled;
    counts.unpooledVplsWhere = SourceLoc{"--unpooled"};
    counts.unpooledVplsSet = true;
    checkVplCounts(counts);
    if (o.frames < 1 || o.warmup < 0 || o.tilingFrames < 1)
        throw InputError(SourceLoc{"--frames"}, "need at least one measured frame");
    Backend backend;
    if (!parseBackend(o.backend, backend)) throw InputError(SourceLoc{"--backend"}, "auto, egl or osmesa");
    const std::vector<std::string> scenes =
        o.only == "gather" || o.only == "replay" || o.only == "skinning" || o.only == "environment"
            ? std::vector<std::string>{}
        : o.scenes.empty()                                               ? defaultScenes()
                                                                         : o.scenes;

    const auto ctx = gpu::GlContext::create(backend);
    const auto& info = ctx->info();
    for (RenderMode m : {RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm}) {
        Config fits;
        fits.render = counts;
        fits.render.mode = m;
        fits.width = w, fits.height = h, fits.resolutionWhere = SourceLoc{"--resolution"};
        checkRenderFits(fits, info.limits);
        fits.width = tw, fits.height = th, fits.resolutionWhere = SourceLoc{"--tiling-resolution"};
        checkRenderFits(fits, info.limits);
    }
    std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    std::printf("vplpool-bench %s, %s\n", VPLPOOL_VERSION, date);
    std::printf("machine: %s\n", hostDescription().c_str());
    std::printf("GL: %s (%s), GL_RENDERER %s, GL_VERSION %s\n", toString(info.backend), info.platform.c_str(),
                info.glRenderer.c_str(), info.glVersion.c_str());
    std::printf("VPLs per frame %d (pooled: pool %d + unpooled %d), U = %d, L = %d; %d warm-up + %d measured frames "
                "(tiling: %d), medians\n\n",
                o.vpls, o.vpls - o.unpooled, o.unpooled, o.maxAdded, o.minRemoved, o.warmup, o.frames, o.tilingFrames);

    std::vector<Row> rows;
    std::string summary;
    char buf[512];
    for (const auto& path : scenes) {
        const auto loadStart = std::chrono::steady_clock::now();
        const Scene scene = loadScene(path);
        std::fprintf(stderr, "vplpool-bench: %s loaded in %.0f ms\n", path.c_str(),
                     std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - loadStart).count());
        Config cfg;
        cfg.scenePath = path;
        validateConfigAgainstScene(scene, cfg);
        const std::string name = fs::path(path).filename().string();
        RenderSettings base;
        base.backend = backend;
        base.vplCount = o.vpls;
        base.unpooledVpls = o.unpooled;
        base.poolMaxAdded = o.maxAdded;
        base.poolMinRemoved = o.minRemoved;

        if (o.only.empty() || o.only == "modes") {
            std::fprintf(stderr, "vplpool-bench: %s, modes at %dx%d\n", name.c_str(), w, h);
            std::vector<Variant> vs;
            // vs[3], vs[4]: pooled and allsm drawing every caster into every VPL shadow face, as
            // before caster culling (Renderer::setCasterCulling): what it saves, and that it
            // changes no pixel.
            for (RenderMode m : {RenderMode::Rsm, RenderMode::Pooled, RenderMode::AllSm, RenderMode::Pooled,
                                 RenderMode::AllSm}) {
                Variant v;
                const bool every = vs.size() >= 3;
                v.name = std::string(toString(m)) + (every ? ", every caster" : "");
                v.settings = base;
                v.settings.mode = m;
                v.renderer = std::make_unique<gpu::Renderer>(scene, v.settings, w, h);
                if (every) v.renderer->setCasterCulling(false);
                vs.push_back(std::move(v));
            }
            cfg.width = w;
            cfg.height = h;
            runInterleaved(vs, scene, cfg, o.warmup, o.frames);
            for (const auto& v : vs) rows.push_back(rowOf("modes", name, w, h, v));
            const double rsm = median(vs[0].frameMs), pooled = median(vs[1].frameMs), allsm = median(vs[2].frameMs);
            const bool same = vs[1].last.linearRgb == vs[3].last.linearRgb && vs[2].last.linearRgb == vs[4].last.linearRgb;
            std::snprintf(buf, sizeof buf,
                          "- %s %dx%d: allsm / pooled = %.2fx, pooled / rsm = %.2fx; caster culling: pooled's VPL "
                          "shadow pass %.2fx, allsm's %.2fx faster, last frames %s\n",
                          name.c_str(), w, h, allsm / pooled, pooled / rsm,
                          passMedian(vs[3], "vpl_shadow") / std::max(passMedian(vs[1], "vpl_shadow"), 1e-9),
                          passMedian(vs[4], "vpl_shadow") / std::max(passMedian(vs[2], "vpl_shadow"), 1e-9),
                          same ? "identical" : "DIFFER");
            summary += buf;
        }
        if (o.only.empty() || o.only == "tiling") {
            std::fprintf(stderr, "vplpool-bench: %s, tiled vs per-pixel at %dx%d\n", name.c_str(), tw, th);
            std::vector<Variant> vs;
            for (bool tiled : {true, false}) {
                Variant v;
                v.name = tiled ? "pooled tiled" : "pooled per-pixel";
                v.settings = base;
                v.settings.mode = RenderMode::Pooled;
                v.settings.tiled = tiled;
                v.renderer = std::make_unique<gpu::Renderer>(scene, v.settings, tw, th);
                vs.push_back(std::move(v));
            }
            cfg.width = tw;
            cfg.height = th;
            runInterleaved(vs, scene, cfg, 1, o.tilingFrames);
            for (const auto& v : vs) rows.push_back(rowOf("tiling", name, tw, th, v));
            // Same pool, same VPLs: the two gather orders must agree.
            double maxDiff = 0, maxValue = 0;
            for (std::size_t i = 0; i < vs[0].last.linearRgb.size(); ++i) {
                maxDiff = std::max(maxDiff, double(std::abs(vs[0].last.linearRgb[i] - vs[1].last.linearRgb[i])));
                maxValue = std::max(maxValue, double(vs[0].last.linearRgb[i]));
            }
            // Frame times only: llvmpipe rasterises a draw when it is flushed, after
            // the pass's closing timestamp, so per-pixel gathering's GPU timer
            // reads near zero there while the compute pass's is right.
            std::snprintf(buf, sizeof buf,
                          "- %s %dx%d: per-pixel / tiled = %.2fx frame time; "
                          "largest image difference %.3g (largest value %.3g)\n",
                          name.c_str(), tw, th, median(vs[1].frameMs) / median(vs[0].frameMs), maxDiff, maxValue);
            summary += buf;
        }
    }

    if (o.only.empty() || o.only == "gather") summary += benchGather(o, backend, rows);
    if (o.only.empty() || o.only == "replay") summary += benchReplay(o, backend, rows);
    if (o.only.empty() || o.only == "environment") summary += benchEnvironment(o, backend, rows);
    if (o.only.empty() || o.only == "skinning") summary += benchSkinning(o, backend, counts, w, h, rows);

    std::printf("| bench | scene | resolution | variant | frame ms | indirect ms | vpl_shadow ms | validation ms | rsm ms | shadow maps/frame |\n");
    std::printf("|---|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    for (const Row& r : rows)
        std::printf("| %s | %s | %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.0f |\n", r.bench.c_str(), r.scene.c_str(),
                    r.resolution.c_str(), r.variant.c_str(), r.frameMs, r.indirectMs, r.vplShadowMs, r.validationMs,
                    r.rsmMs, r.shadowMaps);
    std::printf("\n%s", summary.c_str());

    if (!o.csv.empty()) {
        std::ofstream out(o.csv);
        out << "bench,scene,resolution,variant,frame_ms,indirect_ms,vpl_shadow_ms,validation_ms,rsm_ms,shadow_maps\n";
        for (const Row& r : rows)
            out << r.bench << ',' << r.scene << ',' << r.resolution << ',' << r.variant << ',' << r.frameMs << ','
                << r.indirectMs << ',' << r.vplShadowMs << ',' << r.validationMs << ',' << r.rsmMs << ','
                << r.shadowMaps << '\n';
        if (!out) throw RuntimeFailure("cannot write " + o.csv);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    Options o;
    CLI::App app{"vplpool-bench: frame time of rsm, pooled and allsm at equal VPL count, tiled against per-pixel "
                 "gathering, and the default render's gather per interleave k, side by side in one run"};
    app.add_option("--scene", o.scenes, "scene(s) (.gltf/.glb or generated:NAME); default: the Cornell box with its "
                                        "spot and the statue scan from $VPLPOOL_SCENES");
    app.add_option("--resolution", o.resolution, "WxH for the modes bench")->capture_default_str();
    app.add_option("--tiling-resolution", o.tilingResolution, "WxH for tiled vs per-pixel")->capture_default_str();
    app.add_option("--vpls", o.vpls, "VPLs shaded per frame in every mode")->capture_default_str();
    app.add_option("--unpooled", o.unpooled, "pooled: of those, drawn fresh without visibility")->capture_default_str();
    app.add_option("--max-added", o.maxAdded, "pooled: U, VPLs added per frame")->capture_default_str();
    app.add_option("--min-removed", o.minRemoved, "pooled: L, VPLs retired per frame")->capture_default_str();
    app.add_option("--frames", o.frames, "measured frames per variant (modes)")->capture_default_str();
    app.add_option("--warmup", o.warmup, "frames rendered first and not measured (modes)")->capture_default_str();
    app.add_option("--tiling-frames", o.tilingFrames, "measured frames per variant (tiling; one warm-up)")->capture_default_str();
    app.add_option("--backend", o.backend, "auto | egl | osmesa")->capture_default_str();
    app.add_option("--only", o.only, "modes | tiling | gather | replay | environment | skinning")
        ->check(CLI::IsMember({"modes", "tiling", "gather", "replay", "environment", "skinning"}));
    app.add_option("--config", o.config, "the gather and replay benches' config (its scene, camera, lights, settings)")
        ->capture_default_str();
    app.add_option("--gather-frames", o.gatherFrames, "measured frames per variant (gather; two warm-up)")
        ->capture_default_str();
    app.add_option("--replay-frames", o.replayFrames, "measured frames per variant (replay; two warm-up)")
        ->capture_default_str();
    app.add_option("--skin-frames", o.skinFrames, "measured frames per variant (skinning; two warm-up)")
        ->capture_default_str();
    app.add_option("--environment-frames", o.environmentFrames,
                   "measured frames per variant (environment; two warm-up)")
        ->capture_default_str();
    app.add_option("--csv", o.csv, "also write the table as CSV");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : 2;
    }
    try {
        return run(o);
    } catch (const InputError& e) {
        std::fprintf(stderr, "vplpool-bench: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vplpool-bench: failed: %s\n", e.what());
        return 1;
    }
}
