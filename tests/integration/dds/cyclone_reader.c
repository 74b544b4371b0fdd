/* A plain Eclipse Cyclone DDS (C API) subscriber of rgbdflow topics: the second DDS
 * implementation of the interoperability test (dds_interop_test.cpp). Types come from
 * schemas/msgs/{Common,Pose,Telemetry}.idl compiled by Cyclone's own idlc; nothing of
 * rgbdflow or Fast DDS is linked.
 *
 *   cyclone_reader DOMAIN POSE_TOPIC TELEMETRY_TOPIC GRAPH TIMEOUT_S [ros2]
 *
 * `ros2`: the type names on the wire are those of the ROS 2 DDS mapping
 * (rgbdflow_msgs::msg::dds_::Pose_, ...Telemetry_) instead of the IDL's
 * (rgbdflow::msgs::Pose); same CDR. The topic names are given as they are on the wire.
 *
 * Reads both topics (reliable, transient local, keep all) until the pose topic's
 * end-of-stream marker and a telemetry sample of graph GRAPH with end_of_stream
 * arrived, or the timeout. Telemetry of other graphs on the domain is ignored. Prints "ready" once both
 * readers exist, then one line per sample: pose seq=S x=X y=Y z=Z qx=.. qy=.. qz=.. qw=.. telemetry graph=G
 * nodes=N source_done=D eos=0|1 node=NAME ... and finally "done poses=P pose_eos=0|1 telemetry=T
 * telemetry_eos=0|1". Exit code 0 when both end-of-stream markers arrived, 1 otherwise. The transport comes
 * from $CYCLONEDDS_URI (the test sets loopback, no multicast). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "Pose.h"
#include "Telemetry.h"
#include "dds/dds.h"

#define MAX_SAMPLES 32

static dds_entity_t make_reader(dds_entity_t pp, const dds_topic_descriptor_t* desc, const char* name) {
  const dds_entity_t topic = dds_create_topic(pp, desc, name, NULL, NULL);
  if (topic < 0) {
    fprintf(stderr, "cyclone_reader: dds_create_topic(%s): %s\n", name, dds_strretcode(-topic));
    exit(2);
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(pp, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "cyclone_reader: dds_create_reader(%s): %s\n", name, dds_strretcode(-reader));
    exit(2);
  }
  return reader;
}

int main(int argc, char** argv) {
  if (argc != 6 && !(argc == 7 && strcmp(argv[6], "ros2") == 0)) {
    fprintf(stderr, "usage: cyclone_reader DOMAIN POSE_TOPIC TELEMETRY_TOPIC GRAPH TIMEOUT_S [ros2]\n");
    return 2;
  }
  const char* graph = argv[4];
  dds_topic_descriptor_t pose_desc = rgbdflow_msgs_Pose_desc;
  dds_topic_descriptor_t telemetry_desc = rgbdflow_msgs_Telemetry_desc;
  if (argc == 7) { /* matching is by type name; the layout stays the descriptor's */
    pose_desc.m_typename = "rgbdflow_msgs::msg::dds_::Pose_";
    telemetry_desc.m_typename = "rgbdflow_msgs::msg::dds_::Telemetry_";
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double timeout_s = atof(argv[5]);
  const dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) {
    fprintf(stderr, "cyclone_reader: dds_create_participant: %s\n", dds_strretcode(-pp));
    return 2;
  }
  const dds_entity_t poses = make_reader(pp, &pose_desc, argv[2]);
  const dds_entity_t telemetry = make_reader(pp, &telemetry_desc, argv[3]);
  printf("ready\n");
  fflush(stdout);

  int n_poses = 0, n_telemetry = 0, pose_eos = 0, telemetry_eos = 0;
  unsigned long long eos_seq = 0; /* the end-of-stream marker's seq: the number of poses before it */
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  /* Reliable delivery may repair the first samples after the marker has arrived (the
     writer sent them before this reader had matched it; a heartbeat, ~3 s, repairs
     them): wait for every pose the marker counts, not just for the marker. */
  while ((!pose_eos || (unsigned long long)n_poses < eos_seq || !telemetry_eos) && dds_time() < deadline) {
    void* samples[MAX_SAMPLES] = {NULL};
    dds_sample_info_t infos[MAX_SAMPLES];
    int got = 0;
    int n = dds_take(poses, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const rgbdflow_msgs_Pose* p = samples[i];
      if (p->header.end_of_stream) {
        pose_eos = 1;
        eos_seq = (unsigned long long)p->header.seq;
        printf("pose_eos seq=%llu\n", (unsigned long long)p->header.seq);
        continue;
      }
      ++n_poses;
      const double* t = p->T_world_camera.translation;
      const double* q = p->T_world_camera.rotation_xyzw;
      printf("pose seq=%llu x=%.9f y=%.9f z=%.9f qx=%.9f qy=%.9f qz=%.9f qw=%.9f\n",
             (unsigned long long)p->header.seq, t[0], t[1], t[2], q[0], q[1], q[2], q[3]);
    }
    if (n > 0) {
      dds_return_loan(poses, samples, n);
      got += n;
    }
    for (int i = 0; i < MAX_SAMPLES; ++i) samples[i] = NULL;
    n = dds_take(telemetry, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const rgbdflow_msgs_Telemetry* s = samples[i];
      if (strcmp(s->graph, graph) != 0) continue;
      ++n_telemetry;
      if (s->header.end_of_stream) telemetry_eos = 1;
      printf("telemetry graph=%s nodes=%u source_done=%llu eos=%d", s->graph, (unsigned)s->nodes._length,
             (unsigned long long)s->source_done, (int)s->header.end_of_stream);
      for (unsigned k = 0; k < s->nodes._length; ++k) printf(" node=%s", s->nodes._buffer[k].name);
      printf("\n");
    }
    if (n > 0) {
      dds_return_loan(telemetry, samples, n);
      got += n;
    }
    fflush(stdout);
    if (got == 0) dds_sleepfor(DDS_MSECS(10));
  }
  printf("done poses=%d pose_eos=%d telemetry=%d telemetry_eos=%d\n", n_poses, pose_eos, n_telemetry,
         telemetry_eos);
  fflush(stdout);
  dds_delete(pp);
  return pose_eos && telemetry_eos ? 0 : 1;
}
