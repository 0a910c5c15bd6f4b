# One parameter of a task: a key and its value, both as text.
string key
string value
