#pragma once
// The ground (the config's `ground:`, docs/config.md "Ground"): a horizontal
// disc under the scene, as a photographer's table or sweep. Seen as it is,
// or as a shadow catcher (Material::shadowCatcher): it receives light, shadows
// and the bounce like any surface and sends its bounce back to the object, but
// the image shows only what the scene does to it, as the alpha a compositor
// lays over a backplate: with U its radiance were nothing to shadow it (its
// direct light without visibility) and S its radiance as lit (direct light
// with shadows, plus the bounce), a catcher pixel has
//   alpha = 1 - min(1, Y(S) / Y(U))  and, premultiplied, colour S (1 - 1 / r) where r = Y(S) / Y(U) > 1,
// so a shadow is black at the opacity of the light it takes, and light the
// object throws onto it (brighter than U) is added colour at alpha 0; where no
// light reaches it (Y(U) = 0) it is transparent. Over an opaque background the
// pixel is that colour plus (1 - alpha) x the background.
#include "pipeline/config.h"
#include "pipeline/scene.h"

namespace vpl {

// The disc's default radius, in radii of the scene's bounds, about their centre.
inline constexpr float kGroundExtentRadii = 2.f;

// Adds the ground as one more primitive (a fan of triangles facing +Y, double-sided,
// material "ground"), its bounds to scene.bounds; scene.subjectBounds keeps the
// bounds from before, so the framing and the studio rig ignore the ground.
// Throws InputError at spec.where when the scene has no bounds to place it under.
void addGround(Scene& scene, const GroundSpec& spec);

// The shadow catcher's composite (above): coverage and premultiplied colour from
// the pixel's lit radiance `lit` and the luminance of its unshadowed direct light.
struct CatcherPixel {
    glm::vec3 colour{0.f};
    float alpha = 0.f;
};
CatcherPixel shadowCatcherPixel(const glm::vec3& lit, float unshadowedLuminance);

}  // namespace vpl
