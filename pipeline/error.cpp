#include "pipeline/error.h"

namespace vpl {

std::string SourceLoc::str() const {
    std::string s(file.empty() ? "<input>" : file);
    if (line > 0) {
        s.append(":").append(std::to_string(line));
        if (column > 0) s.append(":").append(std::to_string(column));
    }
    if (!jsonPath.empty()) s.append(": ").append(jsonPath);
    return s;
}

InputError::InputError(SourceLoc where, const std::string& message)
    : std::runtime_error(where.str() + ": " + message), where_(std::move(where)), message_(message) {}

}  // namespace vpl
