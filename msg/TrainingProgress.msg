# Progress of an offline training job (train_agent_node, train_imputer_node). Published when the job starts,
# at every progress period and evaluation (agent) or epoch (imputer), and once more when it ends (done).
Header header
string job                # job name (param job_name; defaults to the node's name)
string task               # "agent" or "imputer"
string algorithm          # td3bc | iql | sac, or the imputation method (corimp, corimp_ctx, mean, ...)
string event              # started | progress | evaluation | epoch | finished | interrupted | failed
int64 step                # agent: updates (offline) or env steps (sac) done; imputer: epochs done
int64 total_steps         # the run's length (imputer: the epoch cap, early stopping may end it sooner)
float64 steps_per_second  # since this process started (a resumed run counts from its checkpoint); 0 if unknown
float64 eta_seconds       # to total_steps at that rate; -1 if unknown
string[] loss_names       # the latest losses: the agent's last update (critic_loss, actor_loss, ...) or the
float64[] loss_values     #   imputer's last epoch (train_loss, validation_loss)
bool evaluated            # false until the agent's first evaluation; the eval_* fields are 0 until then
int64 eval_step           # step of the latest evaluation
float64 eval_return       # its mean undiscounted return
float64 eval_score        # its D4RL-normalised score
float64 best_score        # agent: best eval_score so far; imputer: lowest validation loss so far
int64 best_step           # step (epoch) of best_score; -1 if none yet
bool done                 # the job's last message: event is finished, interrupted or failed
string message            # one line for people: what was written where, or why the job failed
