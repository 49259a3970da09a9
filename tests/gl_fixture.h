#pragma once
// The GPU tests' fixture: one GL context per test on the back end the test is
// instantiated with; a back end that cannot open here skips the test, saying why.
//   class MySuite : public vpltest::GlBackendTest {};
//   VPL_ON_BOTH_BACKENDS(MySuite);      // EGL and OSMesa
//   VPL_ON_DEFAULT_BACKEND(MySuite);    // auto alone, for the costly cases
#include "gpu/context.h"
#include "pipeline/config.h"
#include "pipeline/error.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace vpltest {

class GlBackendTest : public ::testing::TestWithParam<vpl::Backend> {
protected:
    void SetUp() override {
        try {
            ctx_ = vpl::gpu::GlContext::create(GetParam());
        } catch (const vpl::RuntimeFailure& e) {
            GTEST_SKIP() << "back end unavailable: " << e.what();
        }
    }
    std::unique_ptr<vpl::gpu::GlContext> ctx_;
};

// A fixture on Base (::testing::Test, TestWithParam<...>) with a GL context
// on the default back end, for the costly cases run on one back end only;
// where none opens, the test is skipped, saying why.
template <class Base>
class DefaultBackendTest : public Base {
protected:
    void SetUp() override {
        try {
            ctx_ = vpl::gpu::GlContext::create(vpl::Backend::Auto);
        } catch (const vpl::RuntimeFailure& e) {
            GTEST_SKIP() << "no GL back end: " << e.what();
        }
    }
    std::unique_ptr<vpl::gpu::GlContext> ctx_;
};

inline std::string backendName(const ::testing::TestParamInfo<vpl::Backend>& info) { return vpl::toString(info.param); }

}  // namespace vpltest

#define VPL_ON_BOTH_BACKENDS(Suite)                                                                    \
    INSTANTIATE_TEST_SUITE_P(Backends, Suite, ::testing::Values(vpl::Backend::Egl, vpl::Backend::OSMesa), \
                             vpltest::backendName)
#define VPL_ON_DEFAULT_BACKEND(Suite) \
    INSTANTIATE_TEST_SUITE_P(Backends, Suite, ::testing::Values(vpl::Backend::Auto), vpltest::backendName)
