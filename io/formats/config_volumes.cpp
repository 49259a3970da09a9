#include "io/formats/config_volumes.h"

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace vpl {
namespace {

using yaml::describe;
using yaml::Fields;
using yaml::Val;

// Densities and coefficients above this are not media but walls (and their
// products with lengths would overflow float transmittance sums).
constexpr double kMaxCoefficient = 1e6;

// A volume's positions, sizes, scales and matrix entries (metres, or metres per
// volume unit) lie within +-kMaxVolumeExtent: 1000 km, beyond any scene this
// renders (a cloud deck is tens of km), and small enough that the renderers'
// single-precision grid-to-world transform stays finite and invertible: a box
// of up to 2e6 under entries of up to 1e6 puts at most 2e12 in it, so its
// determinant stays under (sqrt(3) * 2e12)^3 ~ 4e37 < FLT_MAX (3.4e38). Scales
// and box sides of at least kMinVolumeExtent keep it above (1e-6 * 1e-6)^3 =
// 1e-36 > FLT_MIN (1.2e-38). Beyond these, "internal error: worldFromGrid is
// not invertible" stopped the render after the config had been accepted.
constexpr double kMaxVolumeExtent = 1e6;
constexpr double kMinVolumeExtent = 1e-6;

std::string shown(double d) {
    std::ostringstream s;
    s << d;
    return s.str();
}

// A number of a volume's placement, refused at its own line and column past the bound.
float extent(const yaml::Reader& r, const Val& v) {
    const double d = r.number(v);
    if (std::abs(d) > kMaxVolumeExtent)
        r.fail(v, "is too large: " + v.node.Scalar() + " (a volume's positions and sizes, in metres, and its scales "
                  "and matrix entries lie within +-" + shown(kMaxVolumeExtent) +
                  ": beyond that its single-precision transform overflows)");
    return float(d);
}

glm::vec3 extents(const yaml::Reader& r, const Val& v) {
    glm::vec3 out = r.vec3(v);  // its shape and finiteness
    for (int a = 0; a < 3; ++a) out[a] = extent(r, r.element(v, std::size_t(a)));
    return out;
}

glm::mat4 parseTransform(const yaml::Reader& r, const Fields& f) {
    if (const Val* m = f.get("matrix")) {
        for (const char* k : {"translation", "rotation", "scale"})
            if (f.has(k)) r.fail(f.keyLoc(k), std::string(k) + " cannot be combined with matrix (give one transform)");
        if (!m->node.IsSequence() || m->node.size() != 16)
            r.fail(*m, "expected 16 numbers (column-major, as glTF's node.matrix), got " + describe(m->node));
        glm::mat4 out;
        for (int i = 0; i < 16; ++i) out[i / 4][i % 4] = extent(r, r.element(*m, std::size_t(i)));
        if (out[0][3] != 0.f || out[1][3] != 0.f || out[2][3] != 0.f || out[3][3] != 1.f)
            r.fail(*m, "must be affine: its bottom row (elements 4, 8, 12, 16) must be 0, 0, 0, 1");
        const float det = glm::determinant(glm::mat3(out));
        if (!std::isfinite(det) || std::abs(det) < 1e-12f) r.fail(*m, "is singular (it flattens the volume)");
        return out;
    }
    glm::mat4 t(1.f);
    if (const Val* p = f.get("translation")) t = glm::translate(t, extents(r, *p));
    if (const Val* p = f.get("rotation")) {
        if (!p->node.IsSequence() || p->node.size() != 4)
            r.fail(*p, "expected a unit quaternion [x, y, z, w] (glTF's order), got " + describe(p->node));
        glm::vec4 q;
        for (int i = 0; i < 4; ++i) q[i] = r.finiteFloat(r.element(*p, std::size_t(i)));
        const float len = glm::length(q);
        if (std::abs(len - 1.f) > 1e-3f)
            r.fail(*p, "must be a unit quaternion (its length is " + std::to_string(len) + ")");
        t = t * glm::mat4_cast(glm::normalize(glm::quat(q.w, q.x, q.y, q.z)));
    }
    if (const Val* p = f.get("scale")) {
        glm::vec3 s;
        if (p->node.IsScalar()) s = glm::vec3(extent(r, *p));
        else s = extents(r, *p);
        for (int a = 0; a < 3; ++a)
            if (!(std::abs(s[a]) > float(kMinVolumeExtent)))
                r.fail(*p, "must not be 0 on any axis (it would flatten the volume; more than " +
                               shown(kMinVolumeExtent) + " is taken)");
        t = glm::scale(t, s);
    }
    return t;
}

VolumeSpec parseVolume(const yaml::Reader& r, const Val& v, const std::string& baseDir) {
    Fields f = r.fields(v, {"file", "grid", "box", "translation", "rotation", "scale", "matrix", "scattering",
                            "absorption", "albedo", "density_scale", "anisotropy"});
    VolumeSpec spec;
    spec.where = f.where;
    spec.gridWhere = f.where;
    const Val* file = f.get("file");
    const Val* box = f.get("box");
    if (file && box) r.fail(f.keyLoc("box"), v.path + ": give either file (an OpenVDB fog grid) or box, not both");
    if (!file && !box)
        r.fail(f.where, v.path + ": a volume needs file: PATH.vdb or box: {min: [x,y,z], max: [x,y,z], density: D}");
    if (file) {
        spec.kind = VolumeSpec::Kind::Vdb;
        const std::string p = r.string(*file);
        if (p.empty()) r.fail(*file, "must not be empty");
        std::filesystem::path path(p);
        spec.file = (path.is_absolute() || baseDir.empty() ? path : std::filesystem::path(baseDir) / path)
                        .lexically_normal()
                        .string();
        spec.fileWhere = file->where;
        if (const Val* g = f.get("grid")) {
            spec.grid = r.string(*g);
            if (spec.grid.empty()) r.fail(*g, "must not be empty (the default is density)");
            spec.gridWhere = g->where;
        }
    } else {
        if (f.has("grid")) r.fail(f.keyLoc("grid"), "grid names a grid in a .vdb file; a box has none");
        spec.kind = VolumeSpec::Kind::Box;
        spec.fileWhere = box->where;
        Fields b = r.fields(*box, {"min", "max", "density"});
        if (const Val* p = b.get("min")) spec.boxMin = extents(r, *p);
        if (const Val* p = b.get("max")) spec.boxMax = extents(r, *p);
        for (int a = 0; a < 3; ++a)
            if (!(spec.boxMax[a] - spec.boxMin[a] >= float(kMinVolumeExtent)))
                r.fail(b.has("max") ? *b.get("max") : *box,
                       "box.max must exceed box.min on every axis, by at least " + shown(kMinVolumeExtent) +
                           " (a thinner side cannot be inverted in single precision)");
        if (const Val* p = b.get("density")) spec.boxDensity = r.floatIn(*p, 0.0, kMaxCoefficient);
    }
    spec.worldFromVolume = parseTransform(r, f);

    const bool coefficients = f.has("scattering") || f.has("absorption");
    const bool albedo = f.has("albedo") || f.has("density_scale");
    if (coefficients && albedo) {
        const char* k = f.has("albedo") ? "albedo" : "density_scale";
        r.fail(f.keyLoc(k), std::string(k) + " cannot be combined with scattering/absorption "
                                             "(give the medium one way: coefficients, or albedo and density_scale)");
    }
    if (const Val* p = f.get("scattering")) spec.sigmaS = r.floatIn(*p, 0.0, kMaxCoefficient);
    if (const Val* p = f.get("absorption")) spec.sigmaA = r.floatIn(*p, 0.0, kMaxCoefficient);
    if (coefficients && !f.has("scattering")) spec.sigmaS = 0.f;  // absorption alone: a purely absorbing medium
    if (albedo) {
        const float a = f.has("albedo") ? r.floatIn(*f.get("albedo"), 0.0, 1.0) : 1.f;
        const float d = f.has("density_scale") ? r.floatIn(*f.get("density_scale"), 0.0, kMaxCoefficient) : 1.f;
        coefficientsFromAlbedo(a, d, spec.sigmaS, spec.sigmaA);
    }
    if (const Val* p = f.get("anisotropy")) {
        const float g = r.finiteFloat(*p);
        if (!(g > -0.99f && g < 0.99f)) r.fail(*p, "must lie in (-0.99, 0.99), got " + std::to_string(g));
        spec.g = g;
    }
    return spec;
}

}  // namespace

std::vector<VolumeSpec> parseVolumes(const yaml::Reader& r, const Val& v, const std::string& baseDir) {
    std::vector<VolumeSpec> out;
    if (v.node.IsNull()) return out;
    if (!v.node.IsSequence()) r.fail(v, "expected a list of volumes, got " + describe(v.node));
    for (std::size_t i = 0; i < v.node.size(); ++i) out.push_back(parseVolume(r, r.element(v, i), baseDir));
    return out;
}

}  // namespace vpl
