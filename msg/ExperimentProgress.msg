# Progress of an experiment grid (experiment_node, launch/experiment.launch): published when the run starts,
# whenever a step ends, every `progress_period` seconds between, and once more when it ends (done).
Header header
string experiment         # the config's name
string out_dir            # the run folder (results.csv is there)
string backend            # local | slurm
string event              # started | progress | step | finished | interrupted | failed
string message            # one line for people: the step that ended, what was written where, or why it failed
int32 cells_total
int32 cells_done          # every step of the cell done: its results row is complete
int32 cells_failed
int32 steps_total         # datasets, corruptions, repairs and trainings, each shared step once
int32 steps_done
int32 steps_failed
int32 steps_running
float64 elapsed_seconds   # of this run (a resumed run counts from its start)
float64 eta_seconds       # from the measured step times; -1 until each kind of step has been measured
bool done                 # the last message: event is finished, interrupted or failed
