H
-- Limits: an endless loop in a sweep run function and a custom law.
print(pcall(ava.sweep, { over = { a = { 1, 2 } }, run = function() while true do end end }))
