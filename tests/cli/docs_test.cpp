// The docs' shell blocks run as written (issue 25: the README's reference and
// compare commands exited 2 for months and nothing noticed). Every ```sh block
// of README.md and docs/*.md has a marker on the line before it:
//   <!-- docs-test: run -->                    this test runs it
//   <!-- docs-test: illustrative: REASON -->   placeholders, a cluster, minutes of work
// A block with no marker fails the test, so a new one is classified when it is
// written. A `run` block runs line by line under `bash -e` in a fresh folder
// that holds copies of the repository's configs/ and tests/goldens/ (copies:
// a config's ../out behind a link would lead into the repository) and a
// `./vplpool` (and `build/vplpool`) that is the binary under test; it must
// exit 0, and every output path it names (`out/...`, an `--out` argument)
// must exist afterwards.
#include "process_util.h"

#include <regex>

using namespace vpltest;

namespace {

struct Block {
    std::string file;  // relative to the repository
    int line = 0;      // of the opening fence
    std::string marker;
    std::string text;
};

std::vector<Block> shellBlocks(const fs::path& root, const std::string& file) {
    std::vector<Block> out;
    const std::vector<std::string> text = lines(slurp(root / file));
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] != "```sh") continue;
        Block b;
        b.file = file;
        b.line = int(i) + 1;
        if (i > 0 && text[i - 1].rfind("<!-- docs-test: ", 0) == 0) b.marker = text[i - 1];
        for (++i; i < text.size() && text[i] != "```"; ++i) b.text += text[i] + "\n";
        out.push_back(b);
    }
    return out;
}

std::vector<Block> allBlocks() {
    const fs::path root = sourceDir();
    std::vector<std::string> files = {"README.md"};
    for (const auto& e : fs::directory_iterator(root / "docs"))
        if (e.path().extension() == ".md") files.push_back("docs/" + e.path().filename().string());
    std::sort(files.begin(), files.end());
    std::vector<Block> blocks;
    for (const auto& f : files)
        for (Block& b : shellBlocks(root, f)) blocks.push_back(std::move(b));
    return blocks;
}

// Runs a shell command; stdout and stderr together.
Result shell(const std::string& cmd) {
    FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
    if (!p) return {-1, "popen failed"};
    std::string out;
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    const int status = ::pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// The output paths a block names: out/... anywhere in it, and each --out argument.
std::vector<std::string> namedOutputs(const std::string& text) {
    std::vector<std::string> out;
    static const std::regex path(R"((?:^|[\s:])(out/[A-Za-z0-9_.\-/]+))"), option(R"(--out\s+([^\s#]+))");
    for (const std::regex* re : {&path, &option})
        for (std::sregex_iterator it(text.begin(), text.end(), *re), end; it != end; ++it) out.push_back((*it)[1]);
    return out;
}

}  // namespace

TEST(Docs, EveryShellBlockIsMarkedAsRunOrIllustrative) {
    const std::vector<Block> blocks = allBlocks();
    ASSERT_FALSE(blocks.empty());
    int run = 0;
    for (const Block& b : blocks) {
        const bool known = b.marker == "<!-- docs-test: run -->" ||
                           (b.marker.rfind("<!-- docs-test: illustrative: ", 0) == 0 && b.marker.size() > 35 &&
                            b.marker.compare(b.marker.size() - 4, 4, " -->") == 0);
        EXPECT_TRUE(known) << b.file << ":" << b.line
                           << ": a ```sh block needs `<!-- docs-test: run -->` or `<!-- docs-test: illustrative: WHY -->` "
                              "on the line before it; it has '" << b.marker << "'";
        run += b.marker == "<!-- docs-test: run -->";
    }
    EXPECT_GE(run, 5) << "the docs should show commands that run";
}

TEST(Docs, TheBlocksMarkedRunRunAsWritten) {
    const fs::path root = sourceDir();
    for (const Block& b : allBlocks()) {
        if (b.marker != "<!-- docs-test: run -->") continue;
        const std::string where = b.file + ":" + std::to_string(b.line);
        const fs::path dir = freshTempDir("docs_" + std::to_string(b.line) + "_" + fs::path(b.file).stem().string());
        fs::copy(root / "configs", dir / "configs", fs::copy_options::recursive);
        fs::create_directories(dir / "tests");
        fs::copy(root / "tests" / "goldens", dir / "tests" / "goldens", fs::copy_options::recursive);
        fs::create_directories(dir / "build");
        for (const fs::path& wrapper : {dir / "vplpool", dir / "build" / "vplpool"}) {
            writeText(wrapper, "#!/bin/sh\nexec '" + binaryPath() + "' \"$@\"\n");
            fs::permissions(wrapper, fs::perms::owner_all);
        }
        writeText(dir / "block.sh", b.text);
        const Result r = shell("cd '" + dir.string() + "' && bash -e block.sh");
        EXPECT_EQ(r.code, 0) << where << " failed:\n" << b.text << "\n" << r.output;
        for (const std::string& named : namedOutputs(b.text))
            EXPECT_TRUE(fs::exists(dir / named)) << where << " names " << named << ", which it did not write";
    }
}

TEST(Docs, TheReadmesOptionTableNamesRendersOptions) {
    // Each row of the README's table of render options opens with options that
    // `vplpool render --help` lists, so the table cannot keep an option that went.
    const std::string help = run("render --help").output;
    ASSERT_NE(help.find("--resolution"), std::string::npos) << help;
    const std::regex row(R"(^\| `(--[a-z-]+))"), more(R"(`(--[a-z-]+))");
    int rows = 0;
    for (const std::string& line : lines(slurp(fs::path(sourceDir()) / "README.md"))) {
        if (!std::regex_search(line, row)) continue;
        ++rows;
        for (std::sregex_iterator it(line.begin(), line.end(), more), end; it != end; ++it)
            EXPECT_NE(help.find("  " + (*it)[1].str() + " "), std::string::npos)
                << "README.md names " << (*it)[1] << ", which `render --help` does not list:\n" << line;
    }
    EXPECT_GE(rows, 10) << "the README's table of render options is gone";
}
