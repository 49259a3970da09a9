// Building programs from shader files: a failed build leaves no GL object
// behind, and a compile error names the file and line it is in, through
// includes. The sources are tables of the test's own, fed through the same
// assembly as the embedded shaders, so nothing broken ships in the binary.
#include "gpu/gl_util.h"
#include "gl_fixture.h"

#include <string>
#include <vector>

using namespace vpl;
using vpl::gpu::Program;
using vpl::gpu::ShaderFiles;

namespace {

const char* kVertex = "void main() { gl_Position = vec4(0.0, 0.0, 0.0, 1.0); }\n";
// uColor is used; uUnused is declared, and dropped by the compiler.
const char* kFragment = "out vec4 c;\nuniform vec4 uColor;\nuniform float uUnused;\nvoid main() { c = uColor; }\n";
// Does not compile: an undeclared name.
const char* kBrokenFragment = "out vec4 c;\nvoid main() { c = undeclaredName; }\n";
// Compiles, but a stage without main() does not link.
const char* kNoMainVertex = "float unused(float x) { return x; }\n";
const char* kCompute = "layout(local_size_x = 1) in;\nvoid main() { undeclaredName; }\n";
// Includes of three lines, so a line number past an include that did not
// resume counting would be off; the broken include errs on its line 2.
const char* kGoodInclude = "float one() {\n    return 1.0;\n}\n";
const char* kBrokenInclude = "// a helper\nfloat two() { return undeclaredInInclude; }\n";
const char* kErrorAfterInclude =
    "out vec4 c;\n#include \"good.glsl\"\n// line 3\nvoid main() { c = vec4(undeclaredInTop); }\n";
const char* kErrorInInclude =
    "out vec4 c;\n#include \"good.glsl\"\n#include \"broken.glsl\"\nvoid main() { c = vec4(one()); }\n";

const ShaderFiles& testFiles() {
    static const ShaderFiles files({{"ok.vert.glsl", kVertex},
                                    {"ok.frag.glsl", kFragment},
                                    {"broken.frag.glsl", kBrokenFragment},
                                    {"no_main.vert.glsl", kNoMainVertex},
                                    {"broken.comp.glsl", kCompute},
                                    {"good.glsl", kGoodInclude},
                                    {"broken.glsl", kBrokenInclude},
                                    {"error_after_include.frag.glsl", kErrorAfterInclude},
                                    {"error_in_include.frag.glsl", kErrorInInclude}});
    return files;
}

// Shader and program objects alive in this context, other than `except`.
// Mesa hands shader and program names out of one namespace, the lowest free
// name first (in a fresh context: 1, 2, 3, ...), so whatever a failed build
// leaked has a name below a shader created after it; the scan goes a margin
// above that probe too, for a driver that numbers otherwise.
std::vector<GLuint> liveObjects(GLuint except) {
    std::vector<GLuint> live;
    for (GLuint n = 1; n < except + 64; ++n)
        if (n != except && (glIsShader(n) || glIsProgram(n))) live.push_back(n);
    return live;
}

std::string names(const std::vector<GLuint>& v) {
    std::string s;
    for (GLuint n : v) s += std::to_string(n) + " ";
    return s;
}

class GlUtil : public vpltest::GlBackendTest {
protected:
    // Builds, expects the RuntimeFailure, then probes for what is still alive.
    template <class Build>
    void expectNoLeak(Build build, const char* what) {
        EXPECT_THROW(build(), RuntimeFailure) << what;
        const GLuint probe = glCreateShader(GL_VERTEX_SHADER);
        ASSERT_NE(probe, 0u);
        EXPECT_TRUE(liveObjects(probe).empty()) << what << " left GL objects " << names(liveObjects(probe))
                                                << "(probe shader " << probe << ")";
        glDeleteShader(probe);
    }
};

TEST_P(GlUtil, FragmentCompileFailureLeavesNoShader) {
    expectNoLeak([] { Program("ok.vert.glsl", "broken.frag.glsl", testFiles()); }, "a fragment compile failure");
}

TEST_P(GlUtil, LinkFailureLeavesNoShaderOrProgram) {
    expectNoLeak([] { Program("no_main.vert.glsl", "ok.frag.glsl", testFiles()); }, "a link failure");
}

TEST_P(GlUtil, ComputeCompileFailureLeavesNoShader) {
    expectNoLeak([] { Program("broken.comp.glsl", testFiles()); }, "a compute compile failure");
}

// Shaders are detached once linked, so a built program holds no shader
// objects alive; its own name goes with it.
TEST_P(GlUtil, AProgramThatBuildsKeepsOnlyItsProgram) {
    {
        const Program p("ok.vert.glsl", "ok.frag.glsl", testFiles());
        ASSERT_TRUE(glIsProgram(p.id()));
        const GLuint probe = glCreateShader(GL_VERTEX_SHADER);
        const std::vector<GLuint> live = liveObjects(probe);
        EXPECT_EQ(live, std::vector<GLuint>{p.id()}) << "alive: " << names(live);
        glDeleteShader(probe);
    }
    const GLuint probe = glCreateShader(GL_VERTEX_SHADER);
    EXPECT_TRUE(liveObjects(probe).empty()) << names(liveObjects(probe));
    glDeleteShader(probe);
}

TEST_P(GlUtil, AMisspeltUniformIsAnErrorAndADroppedOneIsNot) {
    const Program p("ok.vert.glsl", "ok.frag.glsl", testFiles());
    EXPECT_GE(p.loc("uColor"), 0);
    EXPECT_EQ(p.loc("uUnused"), -1);
    EXPECT_NO_THROW(p.set("uUnused", 1.f));
    EXPECT_THROW(p.set("uColour", glm::vec4(1.f)), RuntimeFailure);
    // Looked up once: the cached location is what GL reports.
    EXPECT_EQ(p.loc("uColor"), glGetUniformLocation(p.id(), "uColor"));
}

// The compile error's text, or "" when the build unexpectedly succeeds.
std::string compileError(const std::string& fragmentFile) {
    try {
        Program("ok.vert.glsl", fragmentFile, testFiles());
    } catch (const RuntimeFailure& e) {
        return e.what();
    }
    return "";
}

TEST_P(GlUtil, CompileErrorNamesTheLineInTheEntryFileAfterAnInclude) {
    const std::string e = compileError("error_after_include.frag.glsl");
    EXPECT_NE(e.find("error_after_include.frag.glsl:4:"), std::string::npos) << e;
}

TEST_P(GlUtil, CompileErrorNamesTheIncludedFileAndItsLine) {
    const std::string e = compileError("error_in_include.frag.glsl");
    EXPECT_NE(e.find("broken.glsl:2:"), std::string::npos) << e;
}

// Debug builds report a GL error where it happens (gpu/context.cpp), through
// KHR_debug, which Mesa delivers in non-debug contexts too.
TEST_P(GlUtil, DebugBuildsReportGlErrorsAsTheyHappen) {
#ifdef NDEBUG
    GTEST_SKIP() << "a release build installs no KHR_debug callback";
#else
    EXPECT_TRUE(glIsEnabled(GL_DEBUG_OUTPUT));
    ::testing::internal::CaptureStderr();
    glEnable(0x1234);  // no such capability: GL_INVALID_ENUM
    const std::string reported = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(glGetError(), GLenum(GL_INVALID_ENUM));
    EXPECT_NE(reported.find("GL_INVALID_ENUM"), std::string::npos) << reported;
#endif
}

VPL_ON_BOTH_BACKENDS(GlUtil);

// Both log formats drivers use; lines numbered as shaderSource numbers them
// (file index * 100000 + line), whatever source number the driver reports.
TEST(ShaderLog, SourceStringNumbersBecomeFileNames) {
    const ShaderFiles files({{"a.glsl", ""}, {"b.frag.glsl", ""}});
    EXPECT_EQ(gpu::nameSourceStrings("1:100012(5): error: `x' undeclared\n", files),
              "b.frag.glsl:12:5: error: `x' undeclared\n");
    EXPECT_EQ(gpu::nameSourceStrings("0:100012(5): error: `x' undeclared\n", files),
              "b.frag.glsl:12:5: error: `x' undeclared\n");
    EXPECT_EQ(gpu::nameSourceStrings("0(7) : error C1008: undefined variable\n", files),
              "a.glsl:7 : error C1008: undefined variable\n");
    // A line that is no file's stays as the driver wrote it.
    EXPECT_EQ(gpu::nameSourceStrings("9:900001(1): error: y\n", files), "9:900001(1): error: y\n");
}

}  // namespace
