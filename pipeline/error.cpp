#include "pipeline/error.h"

namespace vpl {

std::string SourceLoc::str() const {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) {
        s += ":" + std::to_string(line);
        if (column > 0) s += ":" + std::to_string(column);
    }
    if (!jsonPath.empty()) s += ": " + jsonPath;
    return s;
}

InputError::InputError(SourceLoc where, const std::string& message)
    : std::runtime_error(where.str() + ": " + message), where_(std::move(where)), message_(message) {}

}  // namespace vpl
