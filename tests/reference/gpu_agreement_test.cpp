// The reference's direct light (bounces 0) against the GPU renderer's
// `direct` mode on the generated scenes, frame for frame from the same
// resolved FrameSetup. Away from shadow and geometry edges both compute the
// same closed form per pixel (the GPU's shadow maps give full visibility
// there), so they must agree to the GPU's storage precision: half-float
// albedo and normals in the G-buffer. Pixels within two pixels of a change in
// visibility of any light (the shadow map's filter and bias move the edge),
// in the visible primitive or of a crease (the rasteriser's fill rule, and
// the shadow map's normal offset reaching into the adjoining wall at a room's
// corners) are left out.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/scene_source.h"
#include "pipeline/frame.h"
#include "reference/reference_renderer.h"
#include "gl_fixture.h"
#include "test_util.h"

#include <algorithm>
#include <cmath>

using namespace vpl;

namespace {

constexpr int kSize = 128;
constexpr int kEdgeMarginPx = 2;

LightSpec newLight(const std::string& name, LightType type, glm::vec3 position, float intensity) {
    LightSpec l;
    l.name = name;
    l.type = type;
    l.position = position;
    l.intensity = intensity;
    return l;
}

struct Agreement {
    int covered = 0, compared = 0;
    double maxRel = 0, meanRel = 0, p99Rel = 0;
    // Texture-filtered surfaces (below): their pixels and the ratio of the
    // GPU's summed radiance over them to the reference's.
    int filtered = 0;
    double filteredRatio = 1;
};

// Relative error per channel, |gpu - ref| / ref, over the unmasked pixels
// whose reference radiance is above 1% of the image's brightest (darker
// pixels: absolute error against that 1%). Primitives marked in `filtered`
// carry a base-colour texture whose colour varies or a normal map: the GPU filters it
// (trilinear mip maps), the reference samples level 0 at the pixel centre
// (reference_renderer.cpp), so they agree on average, not per pixel; they are
// compared by their summed radiance instead.
Agreement measure(const std::vector<float>& gpu, const std::vector<float>& reference,
                  const std::vector<ref::PixelProbe>& probe, const std::vector<bool>& filtered) {
    Agreement a;
    float brightest = 0;
    for (float v : reference) brightest = std::max(brightest, v);
    const float floor = 0.01f * brightest;
    std::vector<double> errors;
    double sumGpu = 0, sumRef = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const auto& p = probe[std::size_t(y) * kSize + x];
            if (p.primitive < 0) continue;
            ++a.covered;
            bool nearEdge = false;
            for (int dy = -kEdgeMarginPx; dy <= kEdgeMarginPx && !nearEdge; ++dy)
                for (int dx = -kEdgeMarginPx; dx <= kEdgeMarginPx && !nearEdge; ++dx) {
                    const int nx = std::clamp(x + dx, 0, kSize - 1), ny = std::clamp(y + dy, 0, kSize - 1);
                    const auto& q = probe[std::size_t(ny) * kSize + nx];
                    nearEdge = q.litBy != p.litBy || q.primitive != p.primitive || glm::dot(q.normal, p.normal) < 0.9f;
                }
            if (nearEdge) continue;
            if (filtered[std::size_t(p.primitive)]) {
                ++a.filtered;
                for (int c = 0; c < 3; ++c) {
                    const std::size_t i = (std::size_t(y) * kSize + x) * 3 + c;
                    sumGpu += gpu[i];
                    sumRef += reference[i];
                }
                continue;
            }
            ++a.compared;
            for (int c = 0; c < 3; ++c) {
                const std::size_t i = (std::size_t(y) * kSize + x) * 3 + c;
                const double e = std::abs(double(gpu[i]) - reference[i]) / std::max(reference[i], floor);
                errors.push_back(e);
            }
        }
    if (sumRef > 0) a.filteredRatio = sumGpu / sumRef;
    if (errors.empty()) return a;
    for (double e : errors) a.meanRel += e / double(errors.size());
    std::sort(errors.begin(), errors.end());
    a.maxRel = errors.back();
    a.p99Rel = errors[std::size_t(0.99 * double(errors.size() - 1))];
    return a;
}

class GpuAgreement : public vpltest::DefaultBackendTest<::testing::Test> {
protected:
    Agreement compare(const std::string& sceneName, const Config& cfg) {
        const Scene scene = loadScene(sceneName);
        validateConfigAgainstScene(scene, cfg);
        const FrameSetup frame = resolveFrame(scene, cfg, 0);
        RenderSettings rs = cfg.render;
        rs.mode = RenderMode::Direct;
        gpu::Renderer gpuRenderer(scene, rs, kSize, kSize);
        const auto gpuImage = gpuRenderer.render(frame);
        ref::ReferenceSettings s;
        s.bounces = 0;
        s.samplesPerPixel = 1;
        const ref::ReferenceRenderer reference(scene, rs, s, kSize, kSize);
        const auto refImage = reference.render(frame);
        std::vector<bool> filtered;
        for (const Primitive& p : scene.primitives) {
            if (p.material < 0) {
                filtered.push_back(false);
                continue;
            }
            const Material& m = scene.materials[std::size_t(p.material)];
            filtered.push_back((m.baseColorTexture.valid() && m.alphaMode != AlphaMode::Mask) || m.normalTexture.valid());
        }
        const Agreement a = measure(gpuImage.linearRgb, refImage.linearRgb, reference.probe(frame), filtered);
        std::printf("[ measured ] %s: %d of %d covered pixels compared; relative error mean %.2e, p99 %.2e, max %.2e; "
                    "%d texture-filtered pixels, radiance ratio %.4f\n",
                    sceneName.c_str(), a.compared, a.covered, a.meanRel, a.p99Rel, a.maxRel, a.filtered, a.filteredRatio);
        return a;
    }
};

}  // namespace

TEST_F(GpuAgreement, RelicRoomSpotAndPointLight) {
    Config cfg;
    cfg.scenePath = "generated:relic_room";
    cfg.width = cfg.height = kSize;
    LightSpec spot = newLight("spot", LightType::Spot, {-1.4f, 2.4f, 1.2f}, 30.f);
    spot.target = glm::vec3(0.f, 1.05f, 0.f);
    spot.color = glm::vec3(1.f, 0.92f, 0.8f);
    spot.innerConeRad = glm::radians(25.f);
    spot.outerConeRad = glm::radians(40.f);
    cfg.lights.push_back(spot);
    // A point light (cube shadow map) with a range window, low at the right.
    LightSpec point = newLight("point", LightType::Point, {1.2f, 1.0f, 0.6f}, 4.f);
    point.color = glm::vec3(0.6f, 0.8f, 1.f);
    point.range = 4.f;
    cfg.lights.push_back(point);
    const Agreement a = compare(cfg.scenePath, cfg);
    // Measured (llvmpipe, 128x128): 13237 of 16384 pixels compared; relative
    // error mean 3.2e-4, p99 5.4e-4, max 8.6e-4: half-float precision (2^-11
    // = 4.9e-4). The limits are about three times that.
    EXPECT_GT(a.compared, a.covered * 3 / 4);
    EXPECT_LT(a.meanRel, 1e-3);
    EXPECT_LT(a.p99Rel, 2e-3);
    EXPECT_LT(a.maxRel, 5e-3);
}

TEST_F(GpuAgreement, TwoRoomsPointLightThroughTheDoor) {
    Config cfg;
    cfg.scenePath = "generated:two_rooms";
    cfg.width = cfg.height = kSize;
    // In the left (red-floored) room: the right room sees its light only through the door.
    cfg.lights.push_back(newLight("left", LightType::Point, {-1.5f, 2.0f, 0.3f}, 6.f));
    cfg.lights.push_back(newLight("right", LightType::Point, {2.0f, 2.2f, -0.8f}, 3.f));
    const Agreement a = compare(cfg.scenePath, cfg);
    // Measured (llvmpipe, 128x128): 12459 of 16384 pixels compared; relative
    // error mean 3.5e-4, p99 5.4e-4, max 1.5e-3.
    EXPECT_GT(a.compared, a.covered * 7 / 10);
    EXPECT_LT(a.meanRel, 1e-3);
    EXPECT_LT(a.p99Rel, 2e-3);
    EXPECT_LT(a.maxRel, 5e-3);
}

// The textured relic room (configs/ci-smoke.yaml's scene): the plinth's normal
// map and the lattice screen's alpha mask (its holes in view and in the
// spot's shadow map: before shadow maps tested alpha, the spot's shadow of the
// screen was solid, max error 1.57), per pixel; the tiled floor's sRGB texture
// by its summed radiance.
TEST_F(GpuAgreement, TexturedRelicRoomSpotThroughTheLattice) {
    Config cfg;
    cfg.scenePath = "generated:relic_room_textured";
    cfg.width = cfg.height = kSize;
    LightSpec spot = newLight("spot", LightType::Spot, {-1.4f, 2.4f, 1.2f}, 30.f);
    spot.target = glm::vec3(-0.6f, 0.6f, -0.8f);  // at the screen: its shadow on the back wall and floor
    spot.outerConeRad = glm::radians(45.f);
    cfg.lights.push_back(spot);
    cfg.lights.push_back(newLight("point", LightType::Point, {1.2f, 2.2f, -1.0f}, 4.f));
    const Agreement a = compare(cfg.scenePath, cfg);
    // Measured (llvmpipe, 128x128): 7033 of 16384 pixels compared; relative
    // error mean 3.7e-4, p99 5.4e-4, max 7.1e-3 (a few pixels on the lattice's
    // bars, whose alpha the GPU filters between texels); 2121 texture-filtered
    // pixels with radiance ratio 1.0096.
    EXPECT_GT(a.compared, a.covered / 3);
    EXPECT_LT(a.meanRel, 1e-3);
    EXPECT_LT(a.p99Rel, 2e-3);
    EXPECT_LT(a.maxRel, 2e-2);
    EXPECT_GT(a.filtered, 1000);
    EXPECT_NEAR(a.filteredRatio, 1.0, 0.02);
}
