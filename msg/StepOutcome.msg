# What the env returned for one control step (sim_node's outcome_topic). Stamped with the time of the state
# the step led to (the joint_states message of that time), so a recorder's clock cannot misplace it.
Header header
float64 reward     # the env's reward for the step
bool terminated    # the task ended the episode (the robot fell)
bool truncated     # the time limit ended the episode
