#pragma once
// The scene on the GPU: each primitive's vertex and index buffers in render
// space, the material textures (colour in sRGB, normal maps linear), and the
// draws every pass makes of them: with the G-buffer's materials, with base
// colour alone (the RSM), or as shadow casters. Requires a current context.
#include "gpu/gl_util.h"
#include "pipeline/caster_clusters.h"
#include "pipeline/motion.h"
#include "pipeline/scene.h"

#include <set>
#include <vector>

namespace vpl::gpu {

inline constexpr int kVertexFloats = 14;  // position 3, normal 3, tangent 4, uv0 2, uv1 2
// COLOR_0's vertex attribute (aColor in gbuffer.vert.glsl, shadow.vert.glsl), from a
// buffer of its own where a primitive has vertex colours; material.glsl reads it
// only there (uVertexColors), so a primitive without keeps its base colour exactly.
inline constexpr int kColorAttribute = 5;

// A shadow pass's two programs: the plain one for opaque casters and the one
// that tests alpha masks (shader files *_masked.*.glsl), drawn only for masked
// primitives: a fragment shader that may discard costs llvmpipe its early
// depth test (light shadow maps 2.5 -> 16.5 ms a frame on the default render
// when every caster went through it). Uniforms both programs share go to both.
struct CasterPrograms {
    Program opaque, masked;
    template <class T>
    void set(const char* name, const T& value) const {
        opaque.set(name, value);
        masked.set(name, value);
    }
};

// Triangles per caster cluster (pipeline/caster_clusters.h): docs/benchmarks.md
// "Culling the VPL shadow maps' casters" has the sizes tried.
inline constexpr int kCasterClusterTriangles = 128;

struct GpuPrimitive {
    VertexArray vao;
    Buffer vertices, indices;
    Buffer colors;  // COLOR_0 as vec4, or none
    GLsizei indexCount = 0;
    int material = -1;
    // The same triangles in clusters, for culled shadow draws: their own index
    // buffer over the same vertices.
    VertexArray clusterVao;
    Buffer clusterIndices;
    std::vector<CasterCluster> clusters;
};

class SceneGpu {
public:
    // Uploads the scene's textures and its geometry, positions minus `origin`
    // (exact: the origin lies on a coarse grid, RenderSpace).
    SceneGpu(const Scene& scene, const glm::dvec3& origin);

    // Where the primitives are for the draws that follow: FrameSetup::pose in
    // render space (empty: all at rest). Each draw sets the primitive's motion
    // on its program (motion.glsl); skinned and morphed primitives are deformed
    // on the CPU and their vertex buffers written again when the skins'
    // matrices or the morph weights change; a moved or deformed primitive's
    // shadow draws skip the caster clusters' culling, whose bounds are the rest pose's.
    void setPose(const GeometryPose& pose);

    // The material of primitive material index `index` (-1 or out of range: glTF's default).
    const Material& materialAt(int index) const;
    // The uniforms and texture unit 0 of materialBaseColor() (material.glsl) on `p`.
    void bindBaseColor(const Program& p, const Material& m) const;
    // The primitives drawn as a layer over the rest (alphaMode BLEND) or not.
    enum class Layer { Opaque, Blend };
    bool hasBlendLayer() const { return hasBlend_; }
    // Every primitive of `layer` with its material bound on `p`, the G-buffer program
    // (base colour on unit 0, emissive 1, normal map 2), for the camera: the
    // back faces of single-sided materials (doubleSided false) are culled, as
    // glTF asks; leaves face culling off. The light's passes (RSM, shadow maps)
    // draw both sides: a single-sided wall still casts its shadow and reflects
    // light from its back, in the reference too (reference_renderer.h).
    // BLEND primitives are drawn only in their own layer (gbuffer.h), and by no
    // light pass below: they cast no shadow and reflect no light into the scene.
    void drawWithMaterials(const Program& p, Layer layer = Layer::Opaque) const;
    // Every primitive but the BLEND ones with its base colour and unlit flag bound on `p` (the RSM).
    void drawWithBaseColor(const Program& p) const;
    // Every primitive but the BLEND ones for a shadow pass whose opaque program is in use: the
    // opaque ones with it, then the alpha-masked ones with the masked program
    // and their base colour bound, so the mask's holes cast no shadow (light
    // shadow maps, VPL shadow maps). Leaves the opaque program in use.
    // With `view`, only the clusters that may be seen in it (a depth-only pass
    // gets the same depth where the view is read: pipeline/caster_clusters.h).
    void drawShadowCasters(const CasterPrograms& p, const CasterView* view = nullptr) const;

private:
    void bindTextureSlot(const Program& p, const char* prefix, int unit, const TextureRef& ref, bool linear) const;

    void drawCasters(const GpuPrimitive& g, const CasterView* view) const;
    // The motion uniforms of primitive `index` on `p` (motion.glsl).
    void applyMotion(const Program& p, std::size_t index) const;
    // The vertex buffer's floats (kVertexFloats per vertex) of `p` with these positions, normals and tangents.
    static std::vector<float> interleaved(const Primitive& p, const std::vector<glm::vec3>& positions,
                                          const std::vector<glm::vec3>& normals, const std::vector<glm::vec4>& tangents);

    bool isBlend(const GpuPrimitive& g) const { return materialAt(g.material).alphaMode == AlphaMode::Blend; }

    const Scene& scene_;
    std::vector<GpuPrimitive> primitives_;
    bool hasBlend_ = false;
    std::vector<glm::mat4> motion_;      // per primitive, render space; empty: all at rest
    std::vector<glm::mat3> motionNormal_;
    glm::dvec3 origin_;
    std::vector<std::vector<glm::mat4>> skinning_;  // the skins' matrices the vertex buffers hold (render space)
    std::vector<std::vector<float>> morphWeights_;  // and the morph weights
    std::set<std::size_t> deformedBuffers_;         // primitives whose vertex buffers hold a deformed shape
    // drawCasters' scratch: the visible ranges, and their offsets as glMultiDrawElements takes them
    mutable DrawRanges ranges_;
    mutable std::vector<const void*> offsets_;
    std::vector<Texture> textures_;        // index as Scene::textures; colour textures in sRGB
    std::vector<Texture> linearTextures_;  // same images uploaded as linear (normal maps)
};

}  // namespace vpl::gpu
