# What a worker declares about a task, e.g. with the button on the phone (Fusaro et al. 2021).

# The worker takes the task: the robot leaves it to them.
uint8 CLAIM=1
# The worker gives a claimed task back.
uint8 RELEASE=2
# The worker finished the task.
uint8 DONE=3

# When the worker declared it.
builtin_interfaces/Time stamp
# Who declared it (an agent name, e.g. "human").
string worker_id
# The task's id, as in the tree's costbt:Task elements.
string task_id
# CLAIM, RELEASE or DONE.
uint8 intention
