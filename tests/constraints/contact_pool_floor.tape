# auvsim tape 1
# nose down 15 deg at full speed into the pool floor (2.44 m deep: a 5.3 m hull cannot pitch further and fit)
init z=1.2 theta=-15 u=1.885 rpm=1500
end 10
