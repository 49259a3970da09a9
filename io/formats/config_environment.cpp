#include "io/formats/config_environment.h"

#include "io/formats/environment_source.h"
#include "io/formats/scene_gen.h"

namespace vpl {

EnvironmentSpec parseEnvironment(const yaml::Reader& r, const yaml::Val& v,
                                 const std::function<std::string(const std::string&)>& resolvePath) {
    using yaml::Val;
    EnvironmentSpec env;
    env.present = true;
    env.where = v.where;
    env.fileWhere = v.where;
    const auto setFile = [&](const Val& f) {
        const std::string file = r.string(f);
        if (file.empty()) r.fail(f, "must not be empty (an .exr or .hdr file, or generated:sky)");
        if (file.rfind(kGeneratedPrefix, 0) == 0 && file != kGeneratedSky)
            r.fail(f, "unknown generated environment '" + file + "'; known: " + kGeneratedSky);
        env.file = resolvePath(file);
        env.fileWhere = f.where;
    };
    if (v.node.IsScalar()) {
        setFile(v);
        return env;
    }
    if (!v.node.IsMap())
        r.fail(v, "expected a file, generated:sky, or a map with file or color, got " + yaml::describe(v.node));
    const yaml::Fields f = r.fields(v, {"file", "color", "intensity", "rotation_deg"});
    const Val* file = f.get("file");
    const Val* color = f.get("color");
    if (file && color) r.fail(*color, "give `file` or `color`, not both");
    if (!file && !color)
        r.fail(v, "needs `file` (an .exr or .hdr image, or generated:sky) or `color` ([r, g, b] radiance)");
    if (file) setFile(*file);
    if (color) env.color = r.nonNegativeVec3(*color);
    if (const Val* p = f.get("intensity")) env.intensity = r.floatIn(*p, 0.0, 1e6);
    if (const Val* p = f.get("rotation_deg")) env.rotationDeg = r.floatIn(*p, -36000.0, 36000.0);
    return env;
}

}  // namespace vpl
