#pragma once
// The part of a console backend that only reads what the unit's diagnostics task and pipeline
// hooks have copied out: the executive's figures (ExecutiveConsoleFeed) and the pictures and
// residuals (PictureStore). SimUnitConsole and JobConsole both answer these endpoints this way;
// what differs between them (status, plan, actions) stays theirs.
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/console/console_backend.hpp"
#include "firmware_host/console/executive_feed.hpp"
#include "firmware_host/console/picture_store.hpp"

namespace procam::console {

class FedConsoleBackend : public ConsoleBackend {
 public:
  ExecutiveConsoleFeed& feed() { return feed_; }
  PictureStore& pictures() { return pictures_; }

  LatencyView latency() override { return feed_.latency(); }
  std::vector<TaskView> tasks() override { return feed_.tasks(); }
  std::vector<CounterSample> counters() override { return feed_.counters(); }
  std::vector<ResidualView> residuals() override { return pictures_.residuals(); }
  std::optional<std::string> image(ImageKind kind, int index) override {
    return pictures_.png(kind, index);
  }

 protected:
  ExecutiveConsoleFeed feed_;
  PictureStore pictures_;
};

}  // namespace procam::console
