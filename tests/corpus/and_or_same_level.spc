# Corner: gr1c gives '&' and '|' the same precedence, left to right: the system's
# only rule reads ((y' | True) & False), which no move satisfies.  With '&'
# binding tighter it would read y' | (True & False), which is easy.
ENV: x;
SYS: y;

SYSTRANS: [] y' | True & False;
SYSGOAL: []<> y;
