# Corner: The system must keep y and also !(y' | True & False).  gr1c reads the
# second as !((y' | True) & False), always true; with '&' binding tighter it
# would be !y', and the two rules could not both hold.
ENV: x;
SYS: y;
SYSINIT: y;
SYSTRANS: [] !(y' | True & False) & [] y';
SYSGOAL: []<>y;
