@
-- S1, found by the fuzzer (a mutated seed): a misspelled option of
-- ava.compare.format_table is not refused, and columns = nil surfaces as
-- "attempt to index a nil value".
print(ava.compare.format_table{ columjs = { { key = "a", title = "A" } }, rows = { { a = 1 } } })
