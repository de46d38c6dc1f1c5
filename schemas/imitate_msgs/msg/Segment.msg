# A labelled sub-movement of a demonstration (start and end inclusive).
string label
builtin_interfaces/Time start
builtin_interfaces/Time end
