@
-- S1: ava.scenario.options with defaults that are not a table.
ava.scenario.options("fuzz", 5)
