/* A Cyclone DDS subscriber of the run's `truth` topic, built from the project's IDL by Cyclone's
 * own code generator (idlc): what a tool of another DDS vendor sees of a run.
 *   cyclone_truth_reader DOMAIN SECONDS OUT_FILE
 * Writes one line per sample: id t x y z phi theta psi u v w p q r tauX tauM tauN (%.17g), and
 * exits 0 after SECONDS; 1 on a bad argument, 3 when an entity cannot be created. The network
 * configuration comes from CYCLONEDDS_URI. */
#include <dds/dds.h>
#include <stdio.h>
#include <stdlib.h>

#include "auvsim_msgs.h"

#define MAX_SAMPLES 64

static int WriteSample(FILE* out, const auvsim_msgs_VehicleTruth* s) {
  fprintf(out, "%u %.17g", (unsigned)s->id, s->t);
  for (int i = 0; i < 6; ++i) fprintf(out, " %.17g", s->eta[i]);
  for (int i = 0; i < 6; ++i) fprintf(out, " %.17g", s->nu[i]);
  for (int i = 0; i < 3; ++i) fprintf(out, " %.17g", s->tau[i]);
  return fprintf(out, "\n") > 0;
}

int main(int argc, char** argv) {
  if (argc != 4) {
    fprintf(stderr, "usage: %s DOMAIN SECONDS OUT_FILE\n", argv[0]);
    return 1;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const double seconds = atof(argv[2]);
  FILE* out = fopen(argv[3], "w");
  if (out == NULL) {
    perror(argv[3]);
    return 1;
  }
  const dds_entity_t participant = dds_create_participant(domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(-participant));
    return 3;
  }
  const dds_entity_t topic =
      dds_create_topic(participant, &auvsim_msgs_VehicleTruth_desc, "truth", NULL, NULL);
  /* The run's truth writers are reliable, volatile, keep last: a best-effort reader matches. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1000);
  const dds_entity_t reader = topic < 0 ? topic : dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) {
    fprintf(stderr, "cannot create the truth reader: %s\n", dds_strretcode(-reader));
    dds_delete(participant);
    return 3;
  }
  void* samples[MAX_SAMPLES] = {NULL};
  dds_sample_info_t infos[MAX_SAMPLES];
  long received = 0;
  const dds_time_t end = dds_time() + (dds_time_t)(seconds * 1e9);
  while (dds_time() < end) {
    const int n = dds_take(reader, samples, infos, MAX_SAMPLES, MAX_SAMPLES);
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      WriteSample(out, (const auvsim_msgs_VehicleTruth*)samples[i]);
      ++received;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (n <= 0) dds_sleepfor(DDS_MSECS(2));
  }
  fclose(out);
  fprintf(stderr, "cyclone_truth_reader: %ld truth samples\n", received);
  dds_delete(participant);
  return 0;
}
