#pragma once
// Reading a synthetic HOPS dataset for training: one split, shuffled per epoch from a seed,
// decoded, optionally augmented (colour jitter; box jitter re-cropping X_H^c and X_O^c from the
// full images), normalised to [-1, 1] and batched, by a prefetch thread.
#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <thread>
#include <vector>

namespace tograsp::dataset {

struct ReaderOptions {
  std::string split = "train";  // "" for every split
  int batch_size = 32;
  bool shuffle = true;
  bool augment = false;
  double colour_jitter = 0.2;  // brightness, contrast and saturation factors in [1 - j, 1 + j]
  double box_jitter = 0.1;     // crop centre and size moved by up to this fraction of the side
  std::uint64_t seed = 0;
  int prefetch = 2;  // batches decoded ahead
  // Data-parallel shares (nets::DistOptions): each global batch of batch_size is cut into
  // `shares` and only shares share_first .. share_first + share_count - 1 are read, each as a
  // batch of its own (possibly empty), in order.
  int shares = 1, share_first = 0, share_count = 1;
};

struct Batch {
  int size = 0;
  int image_size = 0, crop_size = 0;
  // Images, N x 3 x S x S, RGB, (v / 255 - 0.5) / 0.5.
  std::vector<float> x, hand_crop, object_only, object_crop;
  // Where the crops were cut, 6 per sample: for X_H^c then X_O^c (crop_box_features) the
  // square's centre in [-1, 1] of X and log(side / image size). The crops are resized to one
  // size, so only these numbers keep the hand's and the object's size in the image: depth.
  std::vector<float> crop_boxes;
  // Labels, row-major per sample: p_H 3, W_H 9, beta 21, keypoints_3d 63, p_O 3, W_O 9.
  std::vector<float> p_hand, w_hand, beta, keypoints, p_object, w_object;
  std::vector<std::string> category, mesh_id;  // "" for hand-only samples (FHB)
  std::vector<int> index;                      // sample indices
  int global_size = 0;                         // samples of the global batch this is a share of
};

// A sample record's box, [x, y, width, height] in pixels (box_hand, crop_object, ...); throws
// nlohmann::json's exceptions for anything else.
cv::Rect json_box(const nlohmann::json& box);

// A crop's square (square_box of `box`, pixels of X) as the network reads it: centre x, y in
// [-1, 1] of an image of `image_size` pixels, and log(side / image_size).
std::array<float, 3> crop_box_features(const cv::Rect& box, int image_size);

// Appends one sample's images (BGR, X and X_O at the batch's image size, the crops at its crop
// size) to the batch's image arrays, and the features of the boxes (pixels of X) the crops were
// cut from (crop_box_features). Throws InputError for another size or type.
void append_images(Batch& batch, const cv::Mat& x, const cv::Mat& hand_crop,
                   const cv::Mat& object_only, const cv::Mat& object_crop, const cv::Rect& hand_box,
                   const cv::Rect& object_box);

class Reader {
 public:
  // Reads the manifest and the sample records of `split`. Throws InputError for a missing or
  // foreign manifest, a bad record, or no sample in the split.
  Reader(const std::filesystem::path& dir, const ReaderOptions& options);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  std::size_t size() const { return records_.size(); }
  int batches_per_epoch() const;
  // Starts producing the batches of `epoch` (its own order when shuffling) in the background.
  void start_epoch(int epoch);
  // The next batch (share) of the epoch; false when the epoch is over. Rethrows decoding errors.
  bool next(Batch& batch);

 private:
  void produce(int epoch);
  Batch make_batch(const std::vector<std::size_t>& items, int epoch) const;
  void stop();

  std::filesystem::path dir_;
  ReaderOptions options_;
  int image_size_ = 0, crop_size_ = 0;
  std::vector<nlohmann::json> records_;
  std::vector<std::filesystem::path> shard_of_;
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Batch> queue_;
  bool done_ = true, stopping_ = false;
  std::exception_ptr error_;
};

}  // namespace tograsp::dataset
