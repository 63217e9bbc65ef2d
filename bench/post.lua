-- wrk script: POST the JSON body in the file named by $BODY_FILE.
local file = assert(io.open(os.getenv("BODY_FILE"), "r"))
wrk.method = "POST"
wrk.body = file:read("*a")
wrk.headers["Content-Type"] = "application/json"
-- An access key, when the server needs one ($AUTHORIZATION, the whole header value).
local authorization = os.getenv("AUTHORIZATION")
if authorization then
    wrk.headers["Authorization"] = authorization
end
file:close()
