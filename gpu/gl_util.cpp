#include "gpu/gl_util.h"

#include "pipeline/error.h"

#include <string_view>
#include <vector>
#include <utility>

namespace vpl {
extern const std::pair<std::string_view, std::string_view> kEmbeddedShaders[];
extern const int kEmbeddedShadersCount;
}  // namespace vpl

namespace vpl::gpu {

void deleteTexture(GLuint id) { glDeleteTextures(1, &id); }
void deleteBuffer(GLuint id) { glDeleteBuffers(1, &id); }
void deleteFramebuffer(GLuint id) { glDeleteFramebuffers(1, &id); }
void deleteVertexArray(GLuint id) { glDeleteVertexArrays(1, &id); }
void deleteProgram(GLuint id) { glDeleteProgram(id); }
void deleteQuery(GLuint id) { glDeleteQueries(1, &id); }
void deleteShader(GLuint id) { glDeleteShader(id); }

Texture makeTexture(GLenum target) {
    GLuint id = 0;
    glCreateTextures(target, 1, &id);
    return Texture(id);
}

const ShaderFiles& ShaderFiles::embedded() {
    static const ShaderFiles files(
        std::vector<Entry>(kEmbeddedShaders, kEmbeddedShaders + kEmbeddedShadersCount));
    return files;
}

std::string_view ShaderFiles::text(const std::string& file) const {
    for (const Entry& e : entries_)
        if (e.first == file) return e.second;
    throw RuntimeFailure("shader '" + file + "' is not embedded in this binary");
}

namespace {

std::string expandIncludes(const std::string& file, const ShaderFiles& files, int depth) {
    if (depth > 8) throw RuntimeFailure("shader include nesting too deep at '" + file + "'");
    std::string_view text = files.text(file);
    std::string out;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        if (line.rfind("#include \"", 0) == 0) {
            size_t close = line.find('"', 10);
            out += expandIncludes(std::string(line.substr(10, close - 10)), files, depth + 1);
        } else {
            out.append(line);
            out += '\n';
        }
        pos = end + 1;
    }
    return out;
}

// The shader is deleted (by ShaderName) on every way out, the failed compile included.
ShaderName compile(GLenum stage, const std::string& file, const ShaderFiles& files) {
    const std::string src = shaderSource(file, files);
    ShaderName s(glCreateShader(stage));
    const char* p = src.c_str();
    glShaderSource(s.get(), 1, &p, nullptr);
    glCompileShader(s.get());
    GLint ok = 0;
    glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(s.get(), sizeof log, nullptr, log);
        throw RuntimeFailure("shader " + file + " does not compile: " + log);
    }
    return s;
}

}  // namespace

std::string shaderSource(const std::string& file, const ShaderFiles& files) {
    return "#version 450 core\n" + expandIncludes(file, files, 0);
}

namespace {

// Shaders are detached after linking, so they die with their ShaderName
// whether the link succeeds or not; the program dies with its name on failure.
ProgramName link(const std::vector<GLuint>& shaders, const std::string& what) {
    ProgramName p(glCreateProgram());
    for (GLuint s : shaders) glAttachShader(p.get(), s);
    glLinkProgram(p.get());
    for (GLuint s : shaders) glDetachShader(p.get(), s);
    GLint ok = 0;
    glGetProgramiv(p.get(), GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(p.get(), sizeof log, nullptr, log);
        throw RuntimeFailure("program " + what + " does not link: " + log);
    }
    return p;
}

}  // namespace

Program::Program(const std::string& vertexFile, const std::string& fragmentFile, const ShaderFiles& files) {
    const ShaderName vs = compile(GL_VERTEX_SHADER, vertexFile, files);
    const ShaderName fs = compile(GL_FRAGMENT_SHADER, fragmentFile, files);
    id_ = link({vs.get(), fs.get()}, vertexFile + " + " + fragmentFile);
}

Program::Program(const std::string& computeFile, const ShaderFiles& files) {
    const ShaderName cs = compile(GL_COMPUTE_SHADER, computeFile, files);
    id_ = link({cs.get()}, computeFile);
}

}  // namespace vpl::gpu
