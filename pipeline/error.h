#pragma once
// Errors shared by every layer. An expected failure (bad config, invalid glTF,
// unwritable output) is an InputError or a RuntimeFailure carrying *where* it
// happened; only cli/ turns them into messages and exit codes.
#include <stdexcept>
#include <string>

namespace vpl {

// Where in an input a problem sits: a file plus either a line/column (1-based,
// 0 = unknown) or a glTF JSON path such as "meshes[2].primitives[0].indices".
struct SourceLoc {
    std::string file;
    int line = 0;
    int column = 0;
    std::string jsonPath;

    // "file:line:column", "file: meshes[0]", or just "file".
    std::string str() const;
};

// Bad input from the user (scene, config, command line): exit code 2.
class InputError : public std::runtime_error {
public:
    InputError(SourceLoc where, const std::string& message);
    const SourceLoc& where() const { return where_; }
    const std::string& message() const { return message_; }

private:
    SourceLoc where_;
    std::string message_;
};

// Anything else that stops a run (no GL back end, disk full, shader bug): exit code 1.
class RuntimeFailure : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace vpl
