#include "sparse_nav/io/json_writer.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "sparse_nav/core/common/input_error.hpp"
#include "sparse_nav/io/atomic_file.hpp"

namespace sparse_nav::io {
namespace {

TEST(Json, WritesStatsReadably) {
  Json stats = Json::object();
  stats["scans"] = 910;
  stats["per_scan_ms"]["median"] = 0.2;
  stats["per_scan_ms"]["p90"] = 1.5;
  stats["ok"] = true;
  stats["name"] = "intel";
  stats["rmse"] = std::nan("");
  Json& list = stats["k"];
  list.push_back(1);
  list.push_back(10);
  stats["empty_object"] = Json::object();
  stats["empty_array"] = Json::array();
  stats["nothing"] = nullptr;
  EXPECT_EQ(stats.dump(),
            "{\n"
            "  \"scans\": 910,\n"
            "  \"per_scan_ms\": {\n"
            "    \"median\": 0.2,\n"
            "    \"p90\": 1.5\n"
            "  },\n"
            "  \"ok\": true,\n"
            "  \"name\": \"intel\",\n"
            "  \"rmse\": null,\n"
            "  \"k\": [\n"
            "    1,\n"
            "    10\n"
            "  ],\n"
            "  \"empty_object\": {},\n"
            "  \"empty_array\": [],\n"
            "  \"nothing\": null\n"
            "}");
  EXPECT_EQ(stats.dump(0),
            "{\"scans\":910,\"per_scan_ms\":{\"median\":0.2,\"p90\":1.5},\"ok\":true,"
            "\"name\":\"intel\",\"rmse\":null,\"k\":[1,10],\"empty_object\":{},"
            "\"empty_array\":[],\"nothing\":null}");
}

TEST(Json, AssigningAnExistingKeyReplacesIt) {
  Json j;
  j["a"] = 1;
  j["a"] = "two";
  EXPECT_EQ(j.size(), 1U);
  EXPECT_EQ(j.dump(0), "{\"a\":\"two\"}");
}

TEST(Json, NumbersKeepFullPrecision) {
  EXPECT_EQ(Json(0.1).dump(), "0.1");
  EXPECT_EQ(Json(1.0 / 3.0).dump(), "0.3333333333333333");
  EXPECT_EQ(Json(2.0).dump(), "2");
  EXPECT_EQ(Json(1e300).dump(), "1e+300");
  EXPECT_EQ(Json(0.5f).dump(), "0.5");
  EXPECT_EQ(Json(std::numeric_limits<std::int64_t>::min()).dump(), "-9223372036854775808");
  EXPECT_EQ(Json(std::numeric_limits<std::uint64_t>::max()).dump(), "18446744073709551615");
  EXPECT_EQ(Json(std::size_t{42}).dump(), "42");
  EXPECT_EQ(Json(HUGE_VAL).dump(), "null");
  EXPECT_EQ(Json(-HUGE_VAL).dump(), "null");
  EXPECT_EQ(Json(false).dump(), "false");
}

TEST(Json, StringsAreEscaped) {
  EXPECT_EQ(jsonQuote("a\"b\\c\n\t\r\b\f"), "\"a\\\"b\\\\c\\n\\t\\r\\b\\f\"");
  EXPECT_EQ(jsonQuote(std::string("\x01\x1f\x7f", 3)), "\"\\u0001\\u001f\\u007f\"");
  EXPECT_EQ(jsonQuote("Örebro/ü"), "\"Örebro/ü\"");  // UTF-8 passes through
  Json j;
  j["we\"ird"] = "x";
  EXPECT_EQ(j.dump(0), "{\"we\\\"ird\":\"x\"}");
}

TEST(Json, MisuseThrows) {
  Json array = Json::array();
  EXPECT_THROW(array["x"], std::logic_error);
  Json number = 3;
  EXPECT_THROW(number.push_back(1), std::logic_error);
  EXPECT_THROW(number["x"], std::logic_error);
}

TEST(Json, WritesFiles) {
  char t[] = "/tmp/sparse_nav_json_test_XXXXXX";
  const std::string dir = mkdtemp(t);
  Json j;
  j["scans"] = 3;
  writeJson(dir + "/stats.json", j);
  EXPECT_EQ(readFileBytes(dir + "/stats.json"), "{\n  \"scans\": 3\n}\n");
  EXPECT_THROW(writeJson(dir + "/no/stats.json", j), core::InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sparse_nav::io
