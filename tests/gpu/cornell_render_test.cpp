// The Cornell box with its spot light (../shared/scenes/cornell_box): the floor
// is lit, the floor behind the blocks (as seen from the light) is in shadow,
// and no pixel is NaN or Inf, on both back ends. Which floor pixels are in
// shadow is decided by casting rays to the light on the CPU against the same
// triangles, so the test does not depend on where the blocks happen to be.
#include "gpu/context.h"
#include "gpu/renderer.h"
#include "io/formats/gltf_loader.h"
#include "pipeline/frame.h"
#include "gl_fixture.h"
#include "test_util.h"

#include <cmath>

using namespace vpl;

namespace {

// Möller–Trumbore; true when the segment origin + t*dir, t in (eps, maxT), hits the triangle.
bool segmentHits(const glm::vec3& o, const glm::vec3& d, float maxT, const glm::vec3& a, const glm::vec3& b,
                 const glm::vec3& c) {
    const glm::vec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
    const float det = glm::dot(e1, p);
    if (std::abs(det) < 1e-12f) return false;
    const float inv = 1.f / det;
    const glm::vec3 s = o - a;
    const float u = glm::dot(s, p) * inv;
    if (u < 0 || u > 1) return false;
    const glm::vec3 q = glm::cross(s, e1);
    const float v = glm::dot(d, q) * inv;
    if (v < 0 || u + v > 1) return false;
    const float t = glm::dot(e2, q) * inv;
    return t > 1e-3f && t < maxT;
}

bool occluded(const Scene& scene, const glm::vec3& from, const glm::vec3& to) {
    const glm::vec3 d = to - from;
    for (const auto& p : scene.primitives)
        for (size_t i = 0; i + 2 < p.indices.size(); i += 3)
            if (segmentHits(from, d, 0.999f, p.positions[p.indices[i]], p.positions[p.indices[i + 1]],
                            p.positions[p.indices[i + 2]]))
                return true;
    return false;
}

class CornellRender : public vpltest::GlBackendTest {};

TEST_P(CornellRender, LitFloorShadowBehindBlocksNoNaN) {
    VPL_REQUIRE_SCENES(scenes);
    for (const char* file : {"CornellBox_spot.glb", "CornellBox_spot_draco.glb"}) {
        SCOPED_TRACE(file);
        const Scene scene = loadGltfFile(scenes + "/cornell_box/" + file);
        Config cfg;
        cfg.width = cfg.height = 96;
        cfg.render.shadowMapSize = 512;
        cfg.render.toneMap = ToneMap::Clamp;
        cfg.render.mode = RenderMode::Direct;  // direct light alone leaves shadows black
        const FrameSetup frame = resolveFrame(scene, cfg, 0);
        ASSERT_EQ(frame.lights.size(), 1u);
        const glm::vec3 lightPos = frame.lights[0].position;

        gpu::Renderer renderer(scene, cfg.render, cfg.width, cfg.height);
        const auto img = renderer.render(frame);
        const auto pos = renderer.readWorldPositions();

        double litSum = 0, shadowSum = 0;
        int lit = 0, shadowed = 0;
        for (int i = 0; i < cfg.width * cfg.height; ++i) {
            for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(img.linearRgb[i * 3 + c])) << "pixel " << i;
            const glm::vec3 p(pos[i * 4], pos[i * 4 + 1], pos[i * 4 + 2]);
            if (pos[i * 4 + 3] == 0.f || std::abs(p.y - scene.bounds.min.y) > 1e-3f) continue;  // floor only
            // Classify only pixels whose four neighbours agree, away from shadow edges.
            bool anyBlocked = false, allBlocked = true;
            for (glm::vec3 off : {glm::vec3(0.04f, 0, 0), glm::vec3(-0.04f, 0, 0), glm::vec3(0, 0, 0.04f),
                                  glm::vec3(0, 0, -0.04f), glm::vec3(0)}) {
                const bool b = occluded(scene, p + off + glm::vec3(0, 1e-3f, 0), lightPos);
                anyBlocked |= b;
                allBlocked &= b;
            }
            const float r = img.linearRgb[i * 3];
            if (allBlocked) shadowSum += r, ++shadowed;
            else if (!anyBlocked) litSum += r, ++lit;
        }
        ASSERT_GT(lit, 100) << "floor pixels lit";
        ASSERT_GT(shadowed, 20) << "floor pixels the blocks hide from the light";
        const double litMean = litSum / lit, shadowMean = shadowSum / shadowed;
        // The floor under a 23.2 cd light 5.5 units up: E ~ 23.2/5.5^2 ~ 0.77 lx, L = 0.725/pi * E ~ 0.18.
        EXPECT_GT(litMean, 0.05);
        // Direct light only: a shadowed floor receives nothing.
        EXPECT_LT(shadowMean, litMean * 0.02) << "lit " << litMean << " shadowed " << shadowMean;
    }
}

VPL_ON_BOTH_BACKENDS(CornellRender);

}  // namespace
