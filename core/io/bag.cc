#include "core/io/bag.h"

namespace calib {

std::string DescribeTopics(const std::vector<BagTopic>& topics) {
  if (topics.empty()) return "the bag has no topics";
  std::string text = "the bag's topics: ";
  for (std::size_t i = 0; i < topics.size(); ++i) {
    if (i) text += ", ";
    text += topics[i].name + " (" + topics[i].type + ", " +
            std::to_string(topics[i].message_count) +
            (topics[i].message_count == 1 ? " message)" : " messages)");
  }
  return text;
}

}  // namespace calib
