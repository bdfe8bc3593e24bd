// A fresh user-space bus directory per test, removed afterwards.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/can/transport.hpp"

namespace stewart::can::test {

class BusTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (std::filesystem::temp_directory_path() / "stewart-can-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    spec_ = "udp:" + dir_.string() + "/bus";
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }

  std::unique_ptr<Transport> open(std::span<const Filter> filters = {}, bool error_frames = true) {
    OpenResult r = open_transport(spec_, filters, error_frames);
    EXPECT_TRUE(r.ok()) << r.error;
    return std::move(r.transport);
  }

  std::vector<std::filesystem::path> sockets() const {
    std::vector<std::filesystem::path> v;
    for (const auto& e : std::filesystem::directory_iterator(dir_ / "bus"))
      if (e.path().extension() == ".sock") v.push_back(e.path());
    return v;
  }

  std::filesystem::path dir_;
  std::string spec_;
};

}  // namespace stewart::can::test
