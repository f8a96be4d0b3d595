// Family and part names (family.h): the strings shared by the CLI and the
// model file.
#include "hsh/family.h"

#include <gtest/gtest.h>

#include "hsh/error.h"

namespace hsh {
namespace {

TEST(Family, NamesRoundTrip) {
  const auto all = AllFamilies();
  ASSERT_EQ(all.size(), 6u);
  for (Family f : all) EXPECT_EQ(FamilyFromString(ToString(f)), f) << ToString(f);
  EXPECT_EQ(ToString(Family::kHelmholtzHsh), "helmholtz-hsh");
  EXPECT_EQ(ToString(Family::kIsotropicHsh), "isotropic-hsh");
  EXPECT_EQ(ToString(Family::kZernikeIso), "zernike-iso");
  EXPECT_EQ(ToString(Family::kZernikeAniso), "zernike-aniso");
  EXPECT_EQ(ToString(Family::kHalfDiffHsh), "halfdiff-hsh");
  EXPECT_EQ(ToString(Family::kHalfDiffHshAniso), "halfdiff-hsh-aniso");
}

TEST(Family, UnknownNameListsTheValidOnes) {
  try {
    FamilyFromString("nope");
    FAIL() << "FamilyFromString(\"nope\") did not throw";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("nope"), std::string::npos) << what;
    for (Family f : AllFamilies()) EXPECT_NE(what.find(ToString(f)), std::string::npos) << what;
  }
}

TEST(Family, Isotropy) {
  EXPECT_FALSE(IsIsotropic(Family::kHelmholtzHsh));
  EXPECT_TRUE(IsIsotropic(Family::kIsotropicHsh));
  EXPECT_TRUE(IsIsotropic(Family::kZernikeIso));
  EXPECT_FALSE(IsIsotropic(Family::kZernikeAniso));
  EXPECT_TRUE(IsIsotropic(Family::kHalfDiffHsh));
  EXPECT_FALSE(IsIsotropic(Family::kHalfDiffHshAniso));
}

TEST(Family, PartNames) {
  for (Part p : {Part::kReciprocal, Part::kComplement}) EXPECT_EQ(PartFromString(ToString(p)), p);
  EXPECT_THROW(PartFromString("both"), Error);
}

}  // namespace
}  // namespace hsh
