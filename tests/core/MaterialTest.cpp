// Material limits, validation and the gray / density lookup table.
#include "core/Material.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/Error.h"

namespace vitreo::core {
namespace {

std::string messageOf(const Material& m) {
    try {
        m.validate();
    } catch (const ValueError& e) {
        return e.what();
    }
    return {};
}

TEST(Material, DefaultsAndPresetsAreValid) {
    EXPECT_NO_THROW(Material{}.validate());
    EXPECT_NO_THROW(Material::rigid().validate());
    EXPECT_NO_THROW(Material::isotropic(0.5f, 2.0f, 1.0f).validate());
}

TEST(Material, MinAboveMaxIsRejectedWithMessage) {
    Material m = Material::isotropic(0.8f, 1.2f, 0.2f);
    m.minDist[1] = 1.0f;
    m.maxDist[1] = 0.9f;
    const std::string msg = messageOf(m);
    EXPECT_NE(msg.find("minDist[y]"), std::string::npos) << msg;
}

TEST(Material, NegativeAndNonFiniteLimitsAreRejected) {
    Material m = Material::isotropic(0.8f, 1.2f, 0.2f);
    m.maxShear[2] = -0.1f;
    EXPECT_NE(messageOf(m).find("negative"), std::string::npos);
    m = Material::isotropic(0.8f, 1.2f, 0.2f);
    m.maxDist[0] = NAN;
    EXPECT_NE(messageOf(m).find("finite"), std::string::npos);
    m = Material::isotropic(0.8f, 1.2f, 0.2f);
    m.eqMaxShear[0] = 0.5f;  // wider than the hard shear limit
    EXPECT_NE(messageOf(m).find("equilibrium"), std::string::npos);
    EXPECT_THROW(Material::isotropic(1.1f, 1.2f, 0.1f).validate(), ValueError);  // rest invalid
}

TEST(MaterialTable, LinearRampRunsFromRigidToSoft) {
    const Material rigid = Material::rigid();
    const Material soft = Material::isotropic(0.5f, 2.0f, 1.0f);
    const MaterialTable t = MaterialTable::linearRamp(rigid, soft, 11);
    ASSERT_EQ(t.size(), 11u);
    EXPECT_EQ(t.indexForSoftness(0.0f), 0);
    EXPECT_EQ(t.indexForSoftness(1.0f), 10);
    EXPECT_EQ(t.indexForSoftness(0.5f), 5);
    EXPECT_EQ(t.indexForSoftness(7.0f), 10);  // clamped
    EXPECT_FLOAT_EQ(t[0].maxDist[0], 1.0f);
    EXPECT_FLOAT_EQ(t[10].maxDist[0], 2.0f);
    EXPECT_FLOAT_EQ(t[5].maxDist[2], 1.5f);
    EXPECT_FLOAT_EQ(t[5].minDist[1], 0.75f);
    EXPECT_FLOAT_EQ(t[2].maxShear[0], 0.2f);
    for (size_t i = 0; i < t.size(); ++i) EXPECT_NO_THROW(t[i].validate());
    EXPECT_THROW(t.indexForSoftness(NAN), ValueError);
    EXPECT_THROW(MaterialTable().indexForSoftness(0.5f), ValueError);
}

TEST(MaterialTable, ExplicitMaterialsAreValidatedAndAppended) {
    MaterialTable t = MaterialTable::linearRamp(Material::rigid(), Material{}, 4);
    EXPECT_EQ(t.add(Material::isotropic(0.9f, 1.1f, 0.05f)), 4);
    EXPECT_EQ(t.size(), 5u);
    EXPECT_THROW(t.add(Material::isotropic(1.0f, 0.9f, 0.0f)), ValueError);
    EXPECT_EQ(t.size(), 5u);  // unchanged after the failed add
}

TEST(MaterialTable, LinkLimitIsTheAverageOfBothElements) {
    // Fig. 5: each element contributes half of the link.
    MaterialTable t;
    t.add(Material::rigid());
    t.add(Material::isotropic(0.6f, 1.8f, 0.4f));
    for (int axis = 0; axis < 3; ++axis) {
        const auto half = halfLimitsForAxis(t, axis);
        EXPECT_FLOAT_EQ(half[0].lo + half[1].lo, 0.8f);
        EXPECT_FLOAT_EQ(half[0].hi + half[1].hi, 1.4f);
        EXPECT_FLOAT_EQ(half[0].shear + half[1].shear, 0.2f);
        EXPECT_FLOAT_EQ(half[1].hi + half[1].hi, 1.8f);  // a soft-soft link keeps its limit
    }
}

}  // namespace
}  // namespace vitreo::core
