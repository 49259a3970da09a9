#include "gpu/gl_util.h"

#include "pipeline/error.h"

#include <algorithm>
#include <cctype>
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

std::string_view ShaderFiles::text(const std::string& file) const { return entries_[size_t(index(file))].second; }

int ShaderFiles::index(const std::string& file) const {
    for (size_t i = 0; i < entries_.size(); ++i)
        if (entries_[i].first == file) return int(i);
    throw RuntimeFailure("shader '" + file + "' is not embedded in this binary");
}

std::string_view ShaderFiles::name(int index) const {
    return index >= 0 && size_t(index) < entries_.size() ? entries_[size_t(index)].first : std::string_view();
}

namespace {

// GLSL's `#line N S`: the next line is line N of source string S. Mesa does
// not carry S through to every diagnostic (llvmpipe 15 reports source 0 for
// an error in main() after `#line 1 1`), so the line number carries the file
// too: line N of file S is numbered S * kLineStride + N.
constexpr int kLineStride = 100000;

std::string lineDirective(int line, int file) {
    return "#line " + std::to_string(file * kLineStride + line) + " " + std::to_string(file) + "\n";
}

std::string expandIncludes(const std::string& file, const ShaderFiles& files, int depth, std::vector<int>* used) {
    if (depth > 8) throw RuntimeFailure("shader include nesting too deep at '" + file + "'");
    const int self = files.index(file);
    if (used && std::find(used->begin(), used->end(), self) == used->end()) used->push_back(self);
    std::string_view text = files.text(file);
    std::string out = lineDirective(1, self);
    int lineNo = 0;
    size_t pos = 0;
    while (pos < text.size()) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view line = text.substr(pos, end - pos);
        if (++lineNo >= kLineStride) throw RuntimeFailure("shader '" + file + "' is too long to number its lines");
        if (line.rfind("#include \"", 0) == 0) {
            size_t close = line.find('"', 10);
            out += expandIncludes(std::string(line.substr(10, close - 10)), files, depth + 1, used);
            out += lineDirective(lineNo + 1, self);
        } else {
            out.append(line);
            out += '\n';
        }
        pos = end + 1;
    }
    return out;
}

// The shader is deleted (by ShaderName) on every way out, the failed compile included.
ShaderName compile(GLenum stage, const std::string& file, const ShaderFiles& files, std::string& allSources) {
    std::vector<int> used;
    const std::string src = shaderSource(file, files, &used);
    allSources += src;
    ShaderName s(glCreateShader(stage));
    const char* p = src.c_str();
    glShaderSource(s.get(), 1, &p, nullptr);
    glCompileShader(s.get());
    GLint ok = 0;
    glGetShaderiv(s.get(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(s.get(), sizeof log, nullptr, log);
        std::string sources;
        for (int i : used) sources += (sources.empty() ? "" : ", ") + std::to_string(i) + " " + std::string(files.name(i));
        throw RuntimeFailure("shader " + file + " does not compile:\n" + nameSourceStrings(log, files) +
                             "(source strings: " + sources + ")");
    }
    return s;
}

}  // namespace

std::string shaderSource(const std::string& file, const ShaderFiles& files, std::vector<int>* used) {
    return "#version 450 core\n" + expandIncludes(file, files, 0, used);
}

std::string nameSourceStrings(const std::string& log, const ShaderFiles& files) {
    std::string out;
    size_t pos = 0;
    while (pos < log.size()) {
        size_t end = log.find('\n', pos);
        if (end == std::string::npos) end = log.size();
        const std::string line = log.substr(pos, end - pos);
        pos = end + 1;
        // Digits from `at`, as a number and where they end; -1 where there are none.
        auto number = [&](size_t at, size_t& after) {
            after = at;
            while (after < line.size() && std::isdigit(static_cast<unsigned char>(line[after]))) ++after;
            return after > at && after - at < 10 ? std::stoi(line.substr(at, after - at)) : -1;
        };
        // The file and its own line from a number lineDirective wrote ("" where none).
        auto where = [&](int numbered) {
            const std::string_view name = files.name(numbered / kLineStride);
            return name.empty() ? std::string() : std::string(name) + ":" + std::to_string(numbered % kLineStride);
        };
        size_t a = 0, b = 0, c = 0;
        std::string rewritten = line;
        if (number(0, a) >= 0 && a < line.size()) {
            if (line[a] == ':') {  // Mesa: S:L(C): message
                const int l = number(a + 1, b);
                const int col = l >= 0 && b < line.size() && line[b] == '(' ? number(b + 1, c) : -1;
                if (col >= 0 && c < line.size() && line[c] == ')' && !where(l).empty())
                    rewritten = where(l) + ":" + std::to_string(col) + line.substr(c + 1);
            } else if (line[a] == '(') {  // NVIDIA: S(L) : message
                const int l = number(a + 1, b);
                if (l >= 0 && b < line.size() && line[b] == ')' && !where(l).empty())
                    rewritten = where(l) + line.substr(b + 1);
            }
        }
        if (!line.empty()) out += rewritten + "\n";
    }
    return out;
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

Program::Program(const std::string& vertexFile, const std::string& fragmentFile, const ShaderFiles& files)
    : what_(vertexFile + " + " + fragmentFile) {
    const ShaderName vs = compile(GL_VERTEX_SHADER, vertexFile, files, source_);
    const ShaderName fs = compile(GL_FRAGMENT_SHADER, fragmentFile, files, source_);
    id_ = link({vs.get(), fs.get()}, what_);
}

Program::Program(const std::string& computeFile, const ShaderFiles& files) : what_(computeFile) {
    const ShaderName cs = compile(GL_COMPUTE_SHADER, computeFile, files, source_);
    id_ = link({cs.get()}, what_);
}

namespace {

// Whether `name` occurs in `source` as a whole identifier.
bool mentions(const std::string& source, const std::string& name) {
    auto identChar = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    for (size_t at = source.find(name); at != std::string::npos; at = source.find(name, at + 1)) {
        const size_t after = at + name.size();
        if ((at == 0 || !identChar(source[at - 1])) && (after == source.size() || !identChar(source[after])))
            return true;
    }
    return false;
}

}  // namespace

GLint Program::loc(const char* name) const {
    const auto it = locations_.find(name);
    if (it != locations_.end()) return it->second;
    const GLint location = glGetUniformLocation(id_.get(), name);
    // -1 is also what a declared but unused uniform gets; only a name the
    // sources never mention is a bug (uniform arrays and structs: by base name).
    const std::string base = std::string(name).substr(0, std::string(name).find_first_of("[."));
    if (location < 0 && !mentions(source_, base))
        throw RuntimeFailure("uniform '" + std::string(name) + "' is not declared in program " + what_ +
                             " (misspelt?)");
    locations_.emplace(name, location);
    return location;
}

}  // namespace vpl::gpu
