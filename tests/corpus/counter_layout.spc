# Corner: An up/down counter that moves only when pushed; keywords indented, sections
# out of order and repeated, formulas over several lines, comments
# everywhere (also at the very end, with no line break after it).
    SYSGOAL: []<>c = 0   # the bottom
           & []<>c = 3;  # and the top, infinitely often
SYS: c [0,3];
ENV: push;   # a keyword must start its line (blanks before it are fine)
  ENVINIT: !push;
	ENVGOAL: []<>push;
SYSINIT: c=0;
SYSTRANS: [](!push -> (c = 0 -> c' = 0) & (c = 1 -> c' = 1)   # no push, no move
                   & (c = 2 -> c' = 2) & (c = 3 -> c' = 3));
SYSTRANS: [](c = 0 -> c' <= 1) & [](c = 1 -> c' <= 2)
        & [](c = 2 -> c' >= 1) & [](c = 3 -> c' >= 2);
# end