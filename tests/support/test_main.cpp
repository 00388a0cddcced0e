// GoogleTest main that reports "skipped" to CTest (exit 77) when every test that ran was skipped:
// a hardware test without its device or a data test without ../shared is then shown as skipped,
// never as passed.
#include <gtest/gtest.h>

namespace {

class SkipCounter : public testing::EmptyTestEventListener {
 public:
  void OnTestEnd(const testing::TestInfo& info) override {
    ++ran_;
    if (info.result()->Skipped()) ++skipped_;
  }
  bool allSkipped() const { return ran_ > 0 && ran_ == skipped_; }

 private:
  int ran_ = 0;
  int skipped_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  auto* counter = new SkipCounter;  // owned by the listener list
  testing::UnitTest::GetInstance()->listeners().Append(counter);
  const int rc = RUN_ALL_TESTS();
  if (rc == 0 && counter->allSkipped()) return 77;
  return rc;
}
