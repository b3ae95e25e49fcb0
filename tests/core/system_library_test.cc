// core/system_library.h: a system library opened at run time, its functions bound by name, and
// the one-line errors naming the library, the function and the package to install.
#include "headmotion/core/system_library.h"

#include <gtest/gtest.h>

#include <cmath>

namespace headmotion {
namespace {

using internal::SystemLibrary;

TEST(SystemLibrary, BindsAFunctionByItsName) {
  Result<SystemLibrary> libm = SystemLibrary::Open("libm.so.6", "libc6");
  ASSERT_TRUE(libm) << libm.error().ToString();
  EXPECT_EQ(libm->soname(), "libm.so.6");
  double (*cosine)(double) = nullptr;
  ASSERT_TRUE(libm->Bind("cos", cosine));
  ASSERT_NE(cosine, nullptr);
  EXPECT_DOUBLE_EQ(cosine(0.0), 1.0);
  EXPECT_NEAR(cosine(M_PI), -1.0, 1e-15);
}

TEST(SystemLibrary, AMissingLibraryNamesItselfAndThePackage) {
  Result<SystemLibrary> missing =
      SystemLibrary::Open("libheadmotion-absent.so.7", "libheadmotion-absent7");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  const std::string text = missing.error().ToString();
  EXPECT_NE(text.find("cannot load libheadmotion-absent.so.7"), std::string::npos) << text;
  EXPECT_NE(text.find("install the Debian package libheadmotion-absent7"), std::string::npos)
      << text;
  EXPECT_EQ(text.find('\n'), std::string::npos) << text;
}

TEST(SystemLibrary, AMissingFunctionNamesTheLibraryAndLeavesTheSlotAlone) {
  Result<SystemLibrary> libm = SystemLibrary::Open("libm.so.6", "libc6");
  ASSERT_TRUE(libm);
  double (*absent)(double) = nullptr;
  const Status bound = libm->Bind("headmotion_no_such_function", absent);
  ASSERT_FALSE(bound);
  EXPECT_EQ(absent, nullptr);
  const std::string text = bound.error().ToString();
  EXPECT_NE(text.find("libm.so.6 has no function headmotion_no_such_function"), std::string::npos)
      << text;
  EXPECT_EQ(text.find('\n'), std::string::npos) << text;
}

}  // namespace
}  // namespace headmotion
