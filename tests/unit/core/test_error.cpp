#include <gtest/gtest.h>

#include "mogras/core/bytes.hpp"
#include "mogras/core/error.hpp"

TEST(Error, InputErrorNamesFileAndPlace) {
  mogras::InputError e("scene.ply", "line 12", "expected 3 coordinates");
  EXPECT_STREQ(e.what(), "scene.ply: line 12: expected 3 coordinates");
  EXPECT_EQ(e.file(), "scene.ply");
  EXPECT_EQ(e.reason(), "expected 3 coordinates");
}

TEST(Error, CheckThrowsWithMessage) {
  try {
    int n = 3;
    MOGRAS_CHECK(n == 4, "n was " << n);
    FAIL() << "no throw";
  } catch (const mogras::Error& e) {
    EXPECT_NE(std::string(e.what()).find("n was 3"), std::string::npos);
  }
}

TEST(Bytes, RoundTrip) {
  mogras::ByteWriter w;
  w.put<int>(7);
  w.put(std::string("hello"));
  w.put(std::vector<double>{1.5, -2.0});
  mogras::ByteReader r(w.bytes());
  EXPECT_EQ(r.get<int>(), 7);
  std::string s;
  r.get(s);
  EXPECT_EQ(s, "hello");
  std::vector<double> v;
  r.get(v);
  EXPECT_EQ(v, (std::vector<double>{1.5, -2.0}));
  EXPECT_TRUE(r.done());
  EXPECT_THROW(r.get<int>(), mogras::Error);
}
