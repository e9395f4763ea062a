// Model: a HANDLE to a trained network saved as a torch checkpoint file, with its kind and its
// config — never the weights in memory. Graphs pass it from a training node to the nodes that
// evaluate, sample or localize with it; the cache copies the file once (attached to the entry)
// and restores the path. The config is free-form text (key -> value) so that plugins/common need
// not know the networks; the learning plugin reads it back and checks it against the file.
#pragma once

#include <filesystem>
#include <map>
#include <string>

namespace cmpflow::common {

struct Model {
  std::filesystem::path path;                 // the checkpoint file
  std::string kind;                           // "cmp", "nn" or "ln" (learning plugin)
  int format_version = 0;                     // the checkpoint layout the file was written with
  std::map<std::string, std::string> config;  // latent, image_size, space, best epoch, ...

  // The config entry `key`; throws cmpflow::Error naming the model and the keys present.
  const std::string& get(const std::string& key) const;
  // "cmp (latent=16, space=position, ...) at /path/model.pt"
  std::string summary() const;
};

}  // namespace cmpflow::common
