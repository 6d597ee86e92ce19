p
-- Limits: no instruction cap, half a CPU second, measured by the hook.
local n = 0
while true do n = n + 1 end
