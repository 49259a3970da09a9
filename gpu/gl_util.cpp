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

Texture makeTexture(GLenum target) {
    GLuint id = 0;
    glCreateTextures(target, 1, &id);
    return Texture(id);
}

namespace {

std::string_view findShader(const std::string& file) {
    for (int i = 0; i < kEmbeddedShadersCount; ++i)
        if (kEmbeddedShaders[i].first == file) return kEmbeddedShaders[i].second;
    throw RuntimeFailure("shader '" + file + "' is not embedded in this binary");
}

std::string expandIncludes(const std::string& file, int depth) {
    if (depth > 8) throw RuntimeFailure("shader include nesting too deep at '" + file + "'");
    std::string_view text = findShader(file);
    std::string out;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        if (line.rfind("#include \"", 0) == 0) {
            size_t close = line.find('"', 10);
            out += expandIncludes(std::string(line.substr(10, close - 10)), depth + 1);
        } else {
            out.append(line);
            out += '\n';
        }
        pos = end + 1;
    }
    return out;
}

GLuint compile(GLenum stage, const std::string& file) {
    const std::string src = shaderSource(file);
    GLuint s = glCreateShader(stage);
    const char* p = src.c_str();
    glShaderSource(s, 1, &p, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        glDeleteShader(s);
        throw RuntimeFailure("shader " + file + " does not compile: " + log);
    }
    return s;
}

}  // namespace

std::string shaderSource(const std::string& file) {
    return "#version 450 core\n" + expandIncludes(file, 0);
}

namespace {

GLuint link(const std::vector<GLuint>& shaders, const std::string& what) {
    GLuint p = glCreateProgram();
    for (GLuint s : shaders) glAttachShader(p, s);
    glLinkProgram(p);
    for (GLuint s : shaders) glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(p, sizeof log, nullptr, log);
        glDeleteProgram(p);
        throw RuntimeFailure("program " + what + " does not link: " + log);
    }
    return p;
}

}  // namespace

Program::Program(const std::string& vertexFile, const std::string& fragmentFile)
    : id_(link({compile(GL_VERTEX_SHADER, vertexFile), compile(GL_FRAGMENT_SHADER, fragmentFile)},
               vertexFile + " + " + fragmentFile)) {}

Program::Program(const std::string& computeFile) : id_(link({compile(GL_COMPUTE_SHADER, computeFile)}, computeFile)) {}

}  // namespace vpl::gpu
