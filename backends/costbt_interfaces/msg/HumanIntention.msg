# What a worker declares about a task, e.g. with the button on the phone (Fusaro et al. 2021),
# and what the robot reports of its own work (worker_id "robot").

# The worker takes the task: the robot leaves it to them.
uint8 CLAIM=1
# The worker gives a claimed task back.
uint8 RELEASE=2
# The worker finished the task.
uint8 DONE=3
# The worker started working on a task they claimed.
uint8 START=4

# When the worker declared it.
builtin_interfaces/Time stamp
# Who declared it (an agent name, e.g. "human"; "robot" for the robot's own work).
string worker_id
# The task's id, as in the tree's costbt:Task elements.
string task_id
# CLAIM, RELEASE, DONE or START.
uint8 intention
