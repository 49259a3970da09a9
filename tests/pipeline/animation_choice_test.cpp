// Which animations play (pipeline/animation_choice.h): all by default, one by
// index or by name, and a choice the file cannot meet refused at its place.
#include "pipeline/animation_choice.h"

#include <gtest/gtest.h>

using namespace vpl;

namespace {

Scene threeAnimations() {
    Scene s;
    for (const char* name : {"Walk", "Run", "Walk"}) {
        Animation a;
        a.name = name;
        s.animations.push_back(a);
    }
    s.animations[1].durationSec = 2.f;
    return s;
}

std::string errorOf(const std::string& spec) {
    Scene s = threeAnimations();
    try {
        chooseAnimation(s, AnimationChoice{spec, SourceLoc{"--animation"}});
    } catch (const InputError& e) {
        EXPECT_EQ(e.where().file, "--animation");
        return e.what();
    }
    return "";
}

}  // namespace

TEST(AnimationChoice, AllPlayByDefaultAndAnIndexOrANameKeepsOne) {
    Scene all = threeAnimations();
    chooseAnimation(all, AnimationChoice{});
    EXPECT_EQ(all.animations.size(), 3u);
    Scene byIndex = threeAnimations();
    chooseAnimation(byIndex, AnimationChoice{"1", SourceLoc{"--animation"}});
    ASSERT_EQ(byIndex.animations.size(), 1u);
    EXPECT_EQ(byIndex.animations[0].name, "Run");
    EXPECT_EQ(byIndex.animations[0].durationSec, 2.f);
    Scene byName = threeAnimations();
    chooseAnimation(byName, AnimationChoice{"Run", SourceLoc{"--animation"}});
    ASSERT_EQ(byName.animations.size(), 1u);
    EXPECT_EQ(byName.animations[0].durationSec, 2.f);
}

TEST(AnimationChoice, AChoiceTheFileCannotMeetIsRefusedAtItsPlace) {
    EXPECT_NE(errorOf("3").find("the scene has 3 animation(s), 0..2"), std::string::npos) << errorOf("3");
    EXPECT_NE(errorOf("Jump").find("no animation named 'Jump'; the scene has 0 'Walk', 1 'Run', 2 'Walk'"),
              std::string::npos)
        << errorOf("Jump");
    EXPECT_NE(errorOf("Walk").find("animations 0 and 2 share the name; choose by index"), std::string::npos)
        << errorOf("Walk");
    EXPECT_NE(errorOf("-1").find("no animation named '-1'"), std::string::npos) << errorOf("-1");
    Scene none;
    EXPECT_THROW(chooseAnimation(none, AnimationChoice{"0", SourceLoc{"--animation"}}), InputError);
}
