/* vec3.h: the three vector helpers the ODE tests need (tests only). */
#ifndef MFTYRE_TESTS_VEC3_H
#define MFTYRE_TESTS_VEC3_H

#include <math.h>

static inline void cross(const double a[3], const double b[3], double o[3])
{
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2],
           z = a[0] * b[1] - a[1] * b[0];
    o[0] = x;
    o[1] = y;
    o[2] = z;
}

static inline double dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void unit(double a[3])
{
    double l = sqrt(dot(a, a));
    a[0] /= l;
    a[1] /= l;
    a[2] /= l;
}

#endif
