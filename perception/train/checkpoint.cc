#include "perception/train/checkpoint.h"

#include "perception/train/batch_loader.h"

namespace v2v::perception {

Status SaveCheckpoint(torch::nn::Module& net, torch::optim::Optimizer& opt, int step, const std::string& path,
                      const ArchiveWriter& extra) {
  return SaveAtomically(
      [&](const std::string& p) {
        torch::serialize::OutputArchive out;
        net.save(out);
        torch::serialize::OutputArchive opt_out;
        opt.save(opt_out);
        out.write("optimizer", opt_out);
        out.write("step", torch::tensor(static_cast<int64_t>(step)));
        if (extra) {
          torch::serialize::OutputArchive extra_out;
          extra(extra_out);
          out.write("extra", extra_out);
        }
        out.save_to(p);
      },
      path);
}

StatusOr<int> LoadCheckpoint(torch::nn::Module& net, torch::optim::Optimizer& opt, const std::string& path,
                             const ArchiveReader& extra) {
  try {
    torch::serialize::InputArchive in;
    in.load_from(path);
    net.load(in);
    torch::serialize::InputArchive opt_in;
    in.read("optimizer", opt_in);
    opt.load(opt_in);
    torch::Tensor s;
    in.read("step", s);
    if (extra) {
      torch::serialize::InputArchive extra_in;
      in.read("extra", extra_in);
      extra(extra_in);
    }
    return static_cast<int>(s.item<int64_t>());
  } catch (const std::exception& e) {
    return DataLossError("cannot resume from " + path + ": " + e.what());
  }
}

}  // namespace v2v::perception
