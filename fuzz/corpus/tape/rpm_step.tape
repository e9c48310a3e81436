# auvsim tape 1
# propeller step to the 1500 rpm limit at 5 s
init u=1.5 z=20 rpm=1193.662
5.0 rpm=1500
end 50.0
