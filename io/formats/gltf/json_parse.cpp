// The glTF JSON parsed with its nesting bounded, the extensions a file may
// require, and the JSON as tinygltf is handed it (the checks between:
// io/formats/gltf/json_check.cpp).
#include "io/formats/gltf/internal.h"

#include <algorithm>
#include <string>
#include <vector>

namespace vpl::gltf {

namespace {

constexpr std::size_t kMaxJsonDepth = 64;

// The JSON is parsed without recursion, but nlohmann's copy and dump and
// tinygltf's conversion of extras and extensions recurse once per level: bound
// the nesting so that no file can overflow the stack. Real files nest about 8 deep.
void checkNesting(const Container& c, const Json& doc) {
    struct Frame {
        const Json* value;
        Json::const_iterator it;
        std::size_t index;
        std::string label;  // this value's step in the JSON path
    };
    if (!doc.is_structured()) return;
    std::vector<Frame> stack;
    stack.push_back(Frame{&doc, doc.cbegin(), 0, ""});
    while (!stack.empty()) {
        Frame& f = stack.back();
        if (f.it == f.value->cend()) {
            stack.pop_back();
            continue;
        }
        const Json& child = *f.it;
        // Appended piece by piece: `"[" + std::to_string(i)` trips a GCC 12 -Wrestrict false positive.
        std::string label;
        if (f.value->is_object()) {
            if (stack.size() > 1) label = ".";
            label += f.it.key();
        } else {
            label = "[";
            label += std::to_string(f.index);
            label += "]";
        }
        ++f.it;
        ++f.index;
        if (!child.is_structured()) continue;
        if (stack.size() >= kMaxJsonDepth) {
            std::string path;
            for (std::size_t i = 1; i < stack.size(); ++i) path += stack[i].label;
            fail(c.file, path + label, "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        }
        stack.push_back(Frame{&child, child.cbegin(), 0, std::move(label)});
    }
}

}  // namespace

const std::vector<std::string>& supportedRequiredExtensions() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n = {"KHR_draco_mesh_compression",      "KHR_materials_unlit",
                                      "KHR_texture_transform",           "KHR_lights_punctual",
                                      "KHR_materials_emissive_strength", "KHR_mesh_quantization",
                                      "EXT_mesh_gpu_instancing",         "KHR_materials_pbrSpecularGlossiness"};
        if (meshoptDecoderBuilt()) n.push_back("EXT_meshopt_compression");
        return n;
    }();
    return names;
}

Json parseJson(const Container& c) {
    try {
        Json doc = Json::parse(c.json.begin(), c.json.end());
        checkNesting(c, doc);
        return doc;
    } catch (const Json::parse_error& e) {
        // e.byte is the 1-based offset of the offending character.
        int line = 1, column = 1;
        std::size_t end = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, c.json.size());
        for (std::size_t i = 0; i < end; ++i) {
            if (c.json[i] == '\n') {
                ++line;
                column = 1;
            } else {
                ++column;
            }
        }
        std::string what = e.what();
        auto colon = what.find(": ");
        std::string detail = colon == std::string::npos ? what : what.substr(colon + 2);
        // nlohmann quotes the bytes it last read: a binary file's would go to the terminal as they are.
        if (auto quoted = detail.find("; last read:"); quoted != std::string::npos) detail.erase(quoted);
        std::string where = c.binary ? " in the GLB JSON chunk" : "";
        throw InputError(SourceLoc{c.file, line, column, ""}, "JSON syntax error" + where + ": " + detail);
    } catch (const Json::exception& e) {
        // Not a syntax error but a value nlohmann cannot hold (a number overflowing a double).
        std::string what = e.what();
        auto bracket = what.find("] ");
        throw InputError(SourceLoc{c.file, 0, 0, ""},
                         "invalid JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2)));
    }
}

std::string jsonForTinygltf(const Json& doc, const Prepared& prep) {
    Json copy = doc;
    for (std::size_t b = 0; b < prep.fallbackBuffers.size(); ++b)
        if (prep.fallbackBuffers[b]) copy["buffers"][b] = {{"byteLength", 4}, {"uri", "data:application/octet-stream;base64,AAAAAA=="}};
    for (std::size_t m = 0; m < prep.draco.size(); ++m) {
        for (std::size_t p = 0; p < prep.draco[m].size(); ++p) {
            if (!prep.draco[m][p]) continue;
            Json& prim = copy["meshes"][m]["primitives"][p];
            prim.erase("indices");
            prim["extensions"].erase("KHR_draco_mesh_compression");
            if (prim["extensions"].empty()) prim.erase("extensions");
        }
    }
    return copy.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace vpl::gltf
