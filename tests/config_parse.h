#pragma once
// Parsing config text in tests: the config as the file `name` in /cfg, and
// the InputError a bad one gives (a test failure when it gives none).
#include "io/formats/config_yaml.h"
#include "pipeline/error.h"

#include <gtest/gtest.h>

#include <string>

namespace vpltest {

inline vpl::Config parseConfigAs(const std::string& name, const std::string& text) {
    return vpl::parseConfigText(text, name, "/cfg");
}

inline vpl::InputError configErrorAs(const std::string& name, const std::string& text) {
    try {
        parseConfigAs(name, text);
    } catch (const vpl::InputError& e) {
        return e;
    }
    ADD_FAILURE() << "expected an InputError for:\n" << text;
    return vpl::InputError(vpl::SourceLoc{}, "");
}

}  // namespace vpltest
