/* a small vehicle: most names left at their defaults */
#ifndef SMALL_H
#define SMALL_H
#define VEHICLE_NAME "small"
#define L 2.0
#define W 400.0
#define B 400.0
#define STATION_X { -1.0, 0.0, 1.0 }
#define STATION_H { 0.2, 0.3, \
                    0.2 }
#define STATION_B { 0.2, 0.3, 0.2 } // breadth
#define RPM_MAX 1500
#endif
