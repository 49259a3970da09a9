#pragma once
// Small RAII wrappers and helpers over GL objects. Requires a current context.
#include <glad/gl.h>
#include <glm/glm.hpp>

#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace vpl::gpu {

// One GL name with its deleter; movable, not copyable.
template <void (*Delete)(GLuint)>
class GlName {
public:
    GlName() = default;
    explicit GlName(GLuint id) : id_(id) {}
    GlName(GlName&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
    GlName& operator=(GlName&& o) noexcept {
        if (this != &o) { reset(); id_ = std::exchange(o.id_, 0); }
        return *this;
    }
    ~GlName() { reset(); }
    void reset() { if (id_) Delete(id_); id_ = 0; }
    GLuint get() const { return id_; }
    explicit operator bool() const { return id_ != 0; }

private:
    GLuint id_ = 0;
};

void deleteTexture(GLuint id);
void deleteBuffer(GLuint id);
void deleteFramebuffer(GLuint id);
void deleteVertexArray(GLuint id);
void deleteProgram(GLuint id);
void deleteQuery(GLuint id);
void deleteShader(GLuint id);

using Texture = GlName<deleteTexture>;
using Buffer = GlName<deleteBuffer>;
using Framebuffer = GlName<deleteFramebuffer>;
using VertexArray = GlName<deleteVertexArray>;
using ProgramName = GlName<deleteProgram>;
using Query = GlName<deleteQuery>;
using ShaderName = GlName<deleteShader>;

Texture makeTexture(GLenum target);

// Shader files by name: the set embedded at build time (gpu/shaders/), or a
// table of one's own, so tests can feed broken sources through the same
// assembly. Holds views: the table's text must outlive it.
class ShaderFiles {
public:
    using Entry = std::pair<std::string_view, std::string_view>;  // {file name, text}
    explicit ShaderFiles(std::vector<Entry> entries) : entries_(std::move(entries)) {}
    static const ShaderFiles& embedded();
    // Throws RuntimeFailure when `file` is not in the table.
    std::string_view text(const std::string& file) const;
    // A file's place in the table: the source-string number `#line` gives it
    // in assembled sources. Throws RuntimeFailure when `file` is not in the table.
    int index(const std::string& file) const;
    // The file at `index`, or "" where there is none.
    std::string_view name(int index) const;

private:
    std::vector<Entry> entries_;
};

// A linked program built from shader files (by default the embedded ones),
// with `#include "file.glsl"` resolved. Throws RuntimeFailure with the compile
// log (naming the file and line of each error) or the link log; no GL object
// outlives a failed build.
class Program {
public:
    Program() = default;
    Program(const std::string& vertexFile, const std::string& fragmentFile,
            const ShaderFiles& files = ShaderFiles::embedded());
    // A compute program.
    explicit Program(const std::string& computeFile, const ShaderFiles& files = ShaderFiles::embedded());
    GLuint id() const { return id_.get(); }
    void use() const { glUseProgram(id_.get()); }
    // A uniform's location, looked up once per program and name; -1 for one
    // the compiler dropped as unused. A name the program's sources do not
    // declare is a misspelling: throws RuntimeFailure naming it and the files.
    GLint loc(const char* name) const;
    void set(const char* name, int v) const { glProgramUniform1i(id_.get(), loc(name), v); }
    void set(const char* name, float v) const { glProgramUniform1f(id_.get(), loc(name), v); }
    void set(const char* name, const glm::ivec2& v) const { glProgramUniform2i(id_.get(), loc(name), v.x, v.y); }
    void set(const char* name, const glm::vec2& v) const { glProgramUniform2fv(id_.get(), loc(name), 1, &v.x); }
    void set(const char* name, const glm::vec3& v) const { glProgramUniform3fv(id_.get(), loc(name), 1, &v.x); }
    void set(const char* name, const glm::vec4& v) const { glProgramUniform4fv(id_.get(), loc(name), 1, &v.x); }
    void set(const char* name, const glm::mat3& m) const {
        glProgramUniformMatrix3fv(id_.get(), loc(name), 1, GL_FALSE, &m[0][0]);
    }
    void set(const char* name, const glm::mat4& m) const {
        glProgramUniformMatrix4fv(id_.get(), loc(name), 1, GL_FALSE, &m[0][0]);
    }

private:
    ProgramName id_;
    std::string what_;    // its files, for messages
    std::string source_;  // every stage's assembled source, to tell a misspelling from a dropped uniform
    mutable std::unordered_map<std::string, GLint> locations_;
};

// The text of a shader file with includes expanded, each file's lines marked
// `#line` with S its ShaderFiles::index as source string and S * 100000 + N
// as line N, so compile errors can name the file and line (nameSourceStrings).
// `used`, where given, receives the indices of the files it took in.
std::string shaderSource(const std::string& file, const ShaderFiles& files = ShaderFiles::embedded(),
                         std::vector<int>* used = nullptr);

// A compile log with each "S:L(C)" (Mesa) or "S(L)" (NVIDIA) at a line's
// start, L numbered as shaderSource numbers lines, rewritten as "file:line:C"
// or "file:line"; lines in other forms stay as they are.
std::string nameSourceStrings(const std::string& log, const ShaderFiles& files);

}  // namespace vpl::gpu
