G
-- S1: a method of the rows of ava.sweep (prelude 7) called with a dot.
rows.column(5)
