// A headset that stopped reading: it matches the keyframe and frame topics
// with reliable readers whose history holds one sample, never takes, and so
// stops acknowledging. It runs in a process of its own, as a real headset
// would (readers in one process share Cyclone's delivery of a writer's
// samples). Prints "matched" once both readers have matched a writer and
// "rejected N" (on stderr) for the samples refused, whenever that count grows, until it
// is killed. Usage: lungstream_stalled_reader DOMAIN CYCLONE_CONFIG
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "lungstream/proto/dds.h"
#include "lungstream/v1/envelope.h"

using namespace lungstream;

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  dds::ParticipantOptions options;
  options.domain = static_cast<std::uint32_t>(std::atoi(argv[1]));
  options.config = argv[2];
  auto participant = dds::Participant::create(options);
  if (!participant) return 1;
  std::vector<dds::Entity> readers;
  for (const proto::TopicSpec* spec : {&proto::kKeyframeTopic, &proto::kFrameTopic}) {
    const std::string name(spec->name);
    const dds_entity_t topic = dds_create_topic(participant->handle(), &lungstream_v1_Envelope_desc,
                                                name.c_str(), nullptr, nullptr);
    dds_qos_t* qos = dds::make_qos(*spec);
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(qos, 1, 1, 1);
    const dds_entity_t reader = dds_create_reader(participant->handle(), topic, qos, nullptr);
    dds_delete_qos(qos);
    if (topic < 0 || reader < 0) return 1;
    readers.emplace_back(reader);
  }
  bool matched = false;
  std::uint32_t reported = 0;
  for (;;) {
    std::uint32_t matched_readers = 0, rejected = 0;
    for (const dds::Entity& r : readers) {
      dds_subscription_matched_status_t m{};
      dds_sample_rejected_status_t s{};
      if (dds_get_subscription_matched_status(r.handle(), &m) >= 0 && m.current_count > 0)
        ++matched_readers;
      if (dds_get_sample_rejected_status(r.handle(), &s) >= 0) rejected += s.total_count;
    }
    if (!matched && matched_readers == readers.size()) {
      matched = true;
      std::fprintf(stderr, "matched\n");
    }
    if (rejected > reported) {
      reported = rejected;
      std::fprintf(stderr, "rejected %u\n", rejected);
    }
    std::fflush(stderr);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
