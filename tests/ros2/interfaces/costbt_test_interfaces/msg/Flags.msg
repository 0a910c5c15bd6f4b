bool ok
float64[3] gains
string[] names
