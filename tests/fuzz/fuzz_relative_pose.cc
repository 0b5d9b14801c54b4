// Relative-pose imports (evaluate::ReadRelativeTrajectory) in every rotation form: matrix,
// Euler, axis-angle, quaternion, each with the default options and with one variant (Euler
// order and case, degrees, quaternion order, direction) picked by the input's last bytes.

#include "evaluate/pose_import.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace idvo;
  using evaluate::RotationForm;
  if (fuzz::TooLarge(size)) return 0;
  const std::string path = fuzz::WriteInput("relative.txt", data, size);
  // The 12 valid orders in both cases, and a few invalid ones (refused with InputError).
  static const char* const kOrders[] = {"xyz", "xzy", "yxz", "yzx", "zxy",  "zyx", "xyx", "xzx",
                                        "yxy", "yzy", "zxz", "zyz", "XYZ",  "XZY", "YXZ", "YZX",
                                        "ZXY", "ZYX", "XYX", "XZX", "YXY",  "YZY", "ZXZ", "ZYZ",
                                        "xxy", "xYz", "",    "xy",  "xyzx", "abc", "XXX", "z"};
  const uint32_t bits = fuzz::OptionBits(data, size);
  for (const RotationForm form : {RotationForm::kMatrix, RotationForm::kEuler,
                                  RotationForm::kAxisAngle, RotationForm::kQuaternion}) {
    for (int variant = 0; variant < 2; ++variant) {
      evaluate::RelativeFormat format;
      format.rotation = form;
      if (variant == 1) {
        format.euler_order = kOrders[bits % 32];
        format.degrees = (bits >> 5) & 1;
        format.quaternion_order =
            ((bits >> 6) & 1) ? evaluate::QuaternionOrder::kWxyz : evaluate::QuaternionOrder::kXyzw;
        format.direction = ((bits >> 7) & 1) ? evaluate::RelativeDirection::kNextFromCurrent
                                             : evaluate::RelativeDirection::kCurrentFromNext;
      }
      fuzz::RunReader([&] {
        const evaluate::Trajectory t = evaluate::ReadRelativeTrajectory(path, format);
        if (t.frame_ids.size() != t.size()) throw std::logic_error("frame_ids size mismatch");
      });
    }
  }
  return 0;
}
