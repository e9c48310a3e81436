# auvsim tape 1
# rudder step 10 deg at 5 s
init u=1.5 z=20 rpm=1193.662
5.0 rudder=10
end 50.0
