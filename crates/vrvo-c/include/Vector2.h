/*
 * vrvo's RVO::Vector2: RVO2 2.0's two-dimensional vector (float coordinates), its operators and
 * free functions, with RVO2's names and signatures, written for vrvo. Header-only.
 */
#ifndef VRVO_RVO_VECTOR2_H
#define VRVO_RVO_VECTOR2_H

#include <cmath>
#include <ostream>

namespace RVO {

/* A point or vector in the plane: a position (m) or a velocity (m/s). */
class Vector2 {
public:
    /* The zero vector. */
    Vector2() : x_(0.0f), y_(0.0f) {}

    /* The vector (x, y). */
    Vector2(float x, float y) : x_(x), y_(y) {}

    float x() const { return x_; }
    float y() const { return y_; }

    Vector2 operator-() const { return Vector2(-x_, -y_); }

    /* The dot product. */
    float operator*(const Vector2 &other) const { return x_ * other.x_ + y_ * other.y_; }

    Vector2 operator*(float s) const { return Vector2(x_ * s, y_ * s); }

    /* Division by s, as multiplication by 1 / s. */
    Vector2 operator/(float s) const
    {
        const float inverse = 1.0f / s;
        return Vector2(x_ * inverse, y_ * inverse);
    }

    Vector2 operator+(const Vector2 &other) const { return Vector2(x_ + other.x_, y_ + other.y_); }
    Vector2 operator-(const Vector2 &other) const { return Vector2(x_ - other.x_, y_ - other.y_); }

    bool operator==(const Vector2 &other) const { return x_ == other.x_ && y_ == other.y_; }
    bool operator!=(const Vector2 &other) const { return !(*this == other); }

    Vector2 &operator*=(float s)
    {
        x_ *= s;
        y_ *= s;
        return *this;
    }

    Vector2 &operator/=(float s)
    {
        const float inverse = 1.0f / s;
        x_ *= inverse;
        y_ *= inverse;
        return *this;
    }

    Vector2 &operator+=(const Vector2 &other)
    {
        x_ += other.x_;
        y_ += other.y_;
        return *this;
    }

    Vector2 &operator-=(const Vector2 &other)
    {
        x_ -= other.x_;
        y_ -= other.y_;
        return *this;
    }

private:
    float x_;
    float y_;
};

/* s times the vector. */
inline Vector2 operator*(float s, const Vector2 &v) { return v * s; }

/* Writes "(x,y)", as RVO2 does. */
inline std::ostream &operator<<(std::ostream &os, const Vector2 &v)
{
    return os << "(" << v.x() << "," << v.y() << ")";
}

/* The length. */
inline float abs(const Vector2 &v) { return std::sqrt(v * v); }

/* The squared length. */
inline float absSq(const Vector2 &v) { return v * v; }

/* The determinant of the matrix with rows v1 and v2 (the 2-D cross product). */
inline float det(const Vector2 &v1, const Vector2 &v2) { return v1.x() * v2.y() - v1.y() * v2.x(); }

/* The vector scaled to length 1 (not defined for the zero vector). */
inline Vector2 normalize(const Vector2 &v) { return v / abs(v); }

} /* namespace RVO */

#endif /* VRVO_RVO_VECTOR2_H */
